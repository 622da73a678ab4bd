#pragma once
// The search tests' library: thirteen synthetic clips whose facts are known (walks straight,
// curving, backward and sideways, runs, a stand and jumps), each with its group, tags and
// description. Shared by the search unit tests (tests/unit/query/search_test.cpp) and the
// command line's search tests (tests/integration/search_cli_test.cpp).

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "db/library.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb::testing {

struct Planned {
  const char* name;
  const char* group;
  SyntheticGait gait;
  std::map<std::string, std::string> tags;
  const char* description = "";
};

// The planned clips, in this order; every call makes them anew (callers fill in the clips).
std::vector<Planned> PlannedClips();

// A library of its own for the tests that write: the planned walks ("walk-*") only.
class SearchWriteTest : public ::testing::Test {
 protected:
  void SetUp() override;

  TempDir dir_;
  std::string path_;
  std::unique_ptr<Library> library_;
};

}  // namespace motionkb::testing
