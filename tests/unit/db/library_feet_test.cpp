// What the library does with a per-skeleton feet override: stores it, analyses with it, and
// goes back to the joint names when it is removed.

#include <gtest/gtest.h>

#include "db/library.h"
#include "motion/feet.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using testing::GaitSpec;

// The library stores overrides per skeleton and analysis uses them.
TEST(FeetTest, LibraryOverrideTurnsAFootlessSkeletonIntoAWalker) {
  testing::TempDir dir;
  auto library = Library::Open(dir.File("feet.mkb"));
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  GaitSpec spec;
  spec.left_foot = "paw_a";  // names nobody could guess
  spec.right_foot = "paw_b";
  spec.left_toe = "claw_a";
  spec.right_toe = "claw_b";
  testing::SyntheticGait gait = testing::MakeGait(spec);
  auto skeleton_id = (*library)->PutSkeleton(gait.skeleton);
  ASSERT_TRUE(skeleton_id.ok());
  gait.clip.skeleton_id = *skeleton_id;
  gait.clip.name = "creature-walk";
  auto clip_id = (*library)->PutClip(gait.clip);
  ASSERT_TRUE(clip_id.ok()) << clip_id.status().ToString();

  auto before = (*library)->GetClipAnalysis(*clip_id);
  ASSERT_TRUE(before.ok()) << before.status().ToString();
  EXPECT_FALSE(before->has_gait());
  EXPECT_EQ(before->gait, GaitClass::kUnknown);
  EXPECT_FALSE(before->note.empty());

  // A bad override names the joint and changes nothing.
  Status bad = (*library)->SetFeetOverride(*skeleton_id, FeetOverride{"paw_a", "", "paw_c", ""});
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("'paw_c'"), std::string::npos) << bad.ToString();
  auto stored = (*library)->GetFeetOverride(*skeleton_id);
  ASSERT_TRUE(stored.ok());
  EXPECT_FALSE(stored->has_value());

  ASSERT_TRUE(
      (*library)
          ->SetFeetOverride(*skeleton_id, FeetOverride{"paw_a", "claw_a", "paw_b", "claw_b"})
          .ok());
  auto after = (*library)->ReanalyzeClip(*clip_id);
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  EXPECT_EQ(after->feet, FeetSource::kOverride);
  EXPECT_EQ(after->gait, GaitClass::kWalk);
  EXPECT_NEAR(after->facts.speed, spec.speed, 0.02 * spec.speed);

  // Stored, and used for clips stored later.
  auto reread = (*library)->GetClipAnalysis(*clip_id);
  ASSERT_TRUE(reread.ok());
  EXPECT_EQ(reread->gait, GaitClass::kWalk);
  gait.clip.name = "creature-walk-2";
  auto second = (*library)->PutClip(gait.clip);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ((*library)->GetClipAnalysis(*second)->feet, FeetSource::kOverride);

  // Removing the override goes back to names.
  ASSERT_TRUE((*library)->SetFeetOverride(*skeleton_id, std::nullopt).ok());
  auto cleared = (*library)->ReanalyzeClip(*clip_id);
  ASSERT_TRUE(cleared.ok());
  EXPECT_EQ(cleared->feet, FeetSource::kNone);
}

}  // namespace
}  // namespace motionkb
