// Foot detection from joint names and per-skeleton overrides (what the library does with an
// override: tests/unit/db/library_feet_test.cpp).

#include "motion/feet.h"

#include <gtest/gtest.h>

#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using testing::GaitSpec;

struct Naming {
  const char* convention;
  const char* left_foot;
  const char* left_toe;
  const char* right_foot;
  const char* right_toe;
};

class FootNamingTest : public ::testing::TestWithParam<Naming> {};

TEST_P(FootNamingTest, FindsFeetToesHipsAndPelvis) {
  const Naming& n = GetParam();
  GaitSpec spec;
  spec.left_foot = n.left_foot;
  spec.left_toe = n.left_toe;
  spec.right_foot = n.right_foot;
  spec.right_toe = n.right_toe;
  const Skeleton skeleton = testing::SyntheticHumanoid(spec);
  const SkeletonFeet feet = DetectFeet(skeleton);
  ASSERT_TRUE(feet.found()) << feet.note;
  EXPECT_EQ(feet.source, FeetSource::kNames);
  EXPECT_EQ(skeleton.joints[feet.left.foot].name, n.left_foot);
  EXPECT_EQ(skeleton.joints[feet.right.foot].name, n.right_foot);
  EXPECT_EQ(skeleton.joints[feet.left.toe].name, n.left_toe);
  EXPECT_EQ(skeleton.joints[feet.right.toe].name, n.right_toe);
  EXPECT_EQ(skeleton.joints[feet.left.hip].name, "LeftUpLeg");
  EXPECT_EQ(skeleton.joints[feet.right.hip].name, "RightUpLeg");
  EXPECT_EQ(skeleton.joints[feet.pelvis].name, "Hips");
}

INSTANTIATE_TEST_SUITE_P(
    Conventions, FootNamingTest,
    ::testing::Values(Naming{"bandai", "Foot_L", "Toes_L", "Foot_R", "Toes_R"},
                      Naming{"cmu", "LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"},
                      Naming{"mixamo", "mixamorig:LeftFoot", "mixamorig:LeftToeBase",
                             "mixamorig:RightFoot", "mixamorig:RightToeBase"},
                      Naming{"prefix", "l_ankle", "l_toe", "r_ankle", "r_toe"},
                      Naming{"blender", "foot.L", "toe.L", "foot.R", "toe.R"},
                      Naming{"max", "Bip01 L Foot", "Bip01 L Toe0", "Bip01 R Foot", "Bip01 R Toe0"},
                      Naming{"short", "LFoot", "LToe", "RFoot", "RToe"},
                      Naming{"glued", "lfoot", "ltoes", "rfoot", "rtoes"},
                      Naming{"suffix_words", "ankle_left", "ball_left", "ankle_right",
                             "ball_right"},
                      Naming{"upper", "FOOT_L", "TOE_L", "FOOT_R", "TOE_R"}),
    [](const ::testing::TestParamInfo<Naming>& info) { return info.param.convention; });

TEST(FeetTest, NameSidesAndParts) {
  Side side;
  EXPECT_TRUE(NameSide("LowerLeg_L", &side));
  EXPECT_EQ(side, Side::kLeft);
  EXPECT_TRUE(NameSide("RightHand", &side));
  EXPECT_EQ(side, Side::kRight);
  EXPECT_TRUE(NameSide("Bip01 R Calf", &side));
  EXPECT_EQ(side, Side::kRight);
  EXPECT_FALSE(NameSide("Hips", &side));
  EXPECT_FALSE(NameSide("Spine", &side));
  EXPECT_FALSE(NameSide("LowerBack", &side)) << "'lower' is not 'l'";
  EXPECT_FALSE(NameSide("LeftRight", &side)) << "both sides is no side";
  EXPECT_TRUE(NameIsFoot("LeftAnkle"));
  EXPECT_TRUE(NameIsFoot("Foot_L"));
  EXPECT_FALSE(NameIsFoot("LeftFootToe")) << "a toe, not the foot";
  EXPECT_TRUE(NameIsToe("LeftFootToe"));
  EXPECT_FALSE(NameIsFoot("LeftUpLeg"));
  EXPECT_FALSE(NameIsToe("Torso"));
}

TEST(FeetTest, TheShallowestFootAndTheNearestToeWin) {
  Skeleton skeleton = testing::SyntheticHumanoid();
  const int left_toe = skeleton.FindJoint("LeftToeBase");
  const int left_foot = skeleton.FindJoint("LeftFoot");
  // A toe end below the toe and a "foot index" helper below the foot.
  skeleton.joints.push_back({"LeftToe_End", left_toe, {0.0f, 0.0f, 0.05f}, std::nullopt});
  skeleton.joints.push_back({"LeftFootIndex1", left_foot, {0.02f, 0.0f, 0.1f}, std::nullopt});
  ASSERT_TRUE(skeleton.Validate().ok());
  const SkeletonFeet feet = DetectFeet(skeleton);
  ASSERT_TRUE(feet.found());
  EXPECT_EQ(feet.left.foot, left_foot);
  EXPECT_EQ(feet.left.toe, left_toe);
}

TEST(FeetTest, ToesAreOptional) {
  Skeleton skeleton = testing::SyntheticHumanoid();
  for (Joint& joint : skeleton.joints) {
    const size_t toe = joint.name.find("Toe");
    if (toe != std::string::npos) joint.name = joint.name.substr(0, toe) + "Tip";  // LeftTip
  }
  const SkeletonFeet feet = DetectFeet(skeleton);
  ASSERT_TRUE(feet.found());
  EXPECT_EQ(feet.left.toe, -1);
  EXPECT_EQ(feet.right.toe, -1);
}

TEST(FeetTest, NoRecognisableFeetIsNotAnError) {
  Skeleton skeleton = testing::SyntheticHumanoid();
  skeleton.joints[skeleton.FindJoint("RightFoot")].name = "RightPaw";
  const SkeletonFeet feet = DetectFeet(skeleton);
  EXPECT_FALSE(feet.found());
  EXPECT_EQ(feet.source, FeetSource::kNone);
  EXPECT_NE(feet.note.find("right foot"), std::string::npos) << feet.note;
  EXPECT_NE(feet.note.find("motionkb feet"), std::string::npos) << feet.note;
}

TEST(FeetTest, OverridesNameTheJointsOrSayWhatIsWrong) {
  const Skeleton skeleton = testing::SyntheticHumanoid();
  auto feet = FeetFromOverride(skeleton, {"LeftLeg", "", "RightLeg", ""});
  ASSERT_TRUE(feet.ok()) << feet.status().ToString();
  EXPECT_EQ(feet->source, FeetSource::kOverride);
  EXPECT_EQ(feet->left.foot, skeleton.FindJoint("LeftLeg"));
  EXPECT_EQ(feet->left.toe, -1);

  auto unknown = FeetFromOverride(skeleton, {"LeftFoot", "", "RightHoof", ""});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("'RightHoof'"), std::string::npos)
      << unknown.status().ToString();
  EXPECT_NE(unknown.status().message().find("right foot"), std::string::npos);

  auto toe_elsewhere = FeetFromOverride(skeleton, {"LeftFoot", "RightToeBase", "RightFoot", ""});
  ASSERT_FALSE(toe_elsewhere.ok());
  EXPECT_NE(toe_elsewhere.status().message().find("not below the left foot"), std::string::npos)
      << toe_elsewhere.status().ToString();

  auto same = FeetFromOverride(skeleton, {"LeftFoot", "", "LeftFoot", ""});
  EXPECT_FALSE(same.ok());
  auto chain = FeetFromOverride(skeleton, {"LeftLeg", "", "LeftFoot", ""});
  ASSERT_FALSE(chain.ok());
  EXPECT_NE(chain.status().message().find("one chain"), std::string::npos);
  auto missing = FeetFromOverride(skeleton, {"", "", "RightFoot", ""});
  EXPECT_FALSE(missing.ok());
}

}  // namespace
}  // namespace motionkb
