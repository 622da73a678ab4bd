// Retiming (query/retime.h): the same path over a new duration, ends kept, source frames hit
// where output frames land on them, and no foot sliding beyond the source's, on a synthetic
// gait (the same check on a Bandai walk: tests/integration/bandai_query_test.cpp).
#include "query/retime.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/support/query_checks.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

using testing::ExpectRetimedWell;

TEST(RetimeTest, SyntheticWalkSlowerAndFasterKeepsPathAndFeet) {
  testing::GaitSpec spec;
  spec.seconds = 4.0;
  const testing::SyntheticGait gait = testing::MakeGait(spec);
  // The synthetic feet are exactly still during contacts (the source measures 0), and its
  // swing meets the stance with a kink in the foot's velocity that an interpolating cubic
  // rings over for a frame or two (3.6 mm of ankle travel per contact at x1.5, 1.4 mm at
  // x0.75); re-planting the source's contacts takes that away: at most 0.5 mm per contact.
  ExpectRetimedWell(gait.skeleton, gait.clip, 1.5, 0.0005, "synthetic walk x1.5");
  ExpectRetimedWell(gait.skeleton, gait.clip, 0.75, 0.0005, "synthetic walk x0.75");
}

TEST(RetimeTest, BadDurationsAreRejectedNamingTheClip) {
  const testing::SyntheticGait gait = testing::MakeGait({});
  for (double bad : {0.0, -1.0, std::nan(""), 1e9}) {
    auto retimed = RetimeClip(gait.clip, gait.skeleton, bad);
    ASSERT_FALSE(retimed.ok()) << bad;
    EXPECT_EQ(retimed.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(retimed.status().message().find("'" + gait.clip.name + "'"), std::string::npos)
        << retimed.status().message();
  }
  Clip broken = gait.clip;
  broken.rotations.pop_back();
  EXPECT_FALSE(RetimeClip(broken, gait.skeleton, 2.0).ok());
}

TEST(RetimeTest, SingleFrameClipHoldsItsPose) {
  const testing::SyntheticGait gait = testing::MakeGait({});
  Clip one = gait.clip;
  one.root_positions.resize(1);
  one.rotations.resize(one.joint_count);
  if (one.has_translations()) one.translations.resize(one.joint_count);
  auto retimed = RetimeClip(one, gait.skeleton, 1.0);
  ASSERT_TRUE(retimed.ok()) << retimed.status().ToString();
  EXPECT_EQ(retimed->frame_count(), static_cast<int>(std::round(one.fps)) + 1);
  for (int g = 0; g < retimed->frame_count(); ++g) {
    EXPECT_EQ(retimed->root_positions[g], one.root_positions[0]);
  }
}

}  // namespace
}  // namespace motionkb
