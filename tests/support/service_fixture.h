#pragma once
// The service tests' fixture (tests/integration/service_*_test.cpp): a library of three clips
// (walk_a and walk_b in locomotion/walk with style tags, idle at the top; MarkedBvh), a token
// per role, and the real `motionkb serve` over it once a test calls Start(); with the checks
// every service test makes of an answer.

#include <gtest/gtest.h>
#include <httplib.h>

#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "db/library.h"
#include "motion/clip.h"
#include "motion/skeleton.h"
#include "tests/support/service_support.h"
#include "tests/support/test_support.h"

namespace motionkb::testing {

// The whole file at `path` ("" when it cannot be read).
std::string Slurp(const std::string& path);

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override;

  void Store(Library& library, const std::string& name, const std::string& group,
             std::map<std::string, std::string> tags, int frames, double marker);

  void Start(std::vector<std::string> args = {});

  httplib::Headers As(const std::string& role) const;

  // The library's state as text, to prove that a failed request changed nothing.
  std::string Fingerprint();

  // The twelve synthetic walks of testing::StoreSyntheticWalks (tests/service_support.h).
  void StoreSyntheticWalks();

  // A stored clip and its skeleton, read straight from the library file.
  struct Stored {
    Clip clip;
    Skeleton skeleton;
  };
  Stored ReadStored(const std::string& name);

  httplib::Result PostBlend(const nlohmann::json& body, const std::string& role = "reader");

  int64_t ClipId(const std::string& name);

  TempDir temp_;
  std::string library_;
  std::map<std::string, std::string> tokens_;
  ServerProcess server_;
  std::unique_ptr<httplib::Client> client_;
};

// `res` is an RFC 9457 problem with this status: application/problem+json whose status, title
// and detail are there, the detail holding `detail_part` when one is given.
void ExpectProblem(const httplib::Result& res, int status, const std::string& detail_part = "");

// ExpectProblem, and the problem's "field" member names `field`.
void ExpectFieldProblem(const httplib::Result& res, int status, const std::string& field,
                        const std::string& detail_part = "");

}  // namespace motionkb::testing
