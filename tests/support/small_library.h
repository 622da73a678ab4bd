#pragma once
// A small library file for the app/ use-case tests: two three-joint clips (ThreeJointBvh, one
// skeleton), "walk" in group moves/walk and "jog" in moves/run, imported as `motionkb import`
// does. Header only: the app tests that use it link motionkb_app already.

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "app/library_import.h"
#include "db/library.h"
#include "tests/support/test_support.h"
#include "tests/support/three_joint_bvh.h"

namespace motionkb::testing {

class SmallLibraryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto library = Library::Open(temp_.File("lib.mkb"));
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    library_ = std::move(*library);
    const auto walk = [](int f) {
      return std::to_string(f) + " 90 0 0 0 0 " + std::to_string(f) + " 0 0 0 0 0";
    };
    for (const auto& [name, group] : {std::pair{"walk", "moves/walk"}, {"jog", "moves/run"}}) {
      ImportOptions options;
      options.group = group;
      options.tags = {{"style", "plain"}};
      const std::string path = temp_.Write(std::string(name) + ".bvh", ThreeJointBvh(8, walk));
      const ImportReport report = ImportMotionFiles(*library_, {path}, options);
      ASSERT_TRUE(report.ok() && report.clips == 1)
          << (report.files.empty() ? "" : report.files[0].error);
    }
  }

  // The clip's record as stored now.
  ClipInfo Clip(const std::string& name) {
    auto info = library_->FindClip(name);
    EXPECT_TRUE(info.ok()) << info.status().ToString();
    return info.ok() ? *info : ClipInfo{};
  }

  TempDir temp_;
  std::unique_ptr<Library> library_;
};

}  // namespace motionkb::testing
