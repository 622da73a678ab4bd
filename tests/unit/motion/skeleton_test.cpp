// Skeleton: validation rules, joint lookup, structural comparison.
#include "motion/skeleton.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace motionkb {
namespace {

// hips -> spine -> head, hips -> leg; an end site above the head.
Skeleton MakeSkeleton() {
  Skeleton s;
  s.name = "test";
  s.joints = {
      {"hips", -1, {0.0f, 1.0f, 0.0f}, std::nullopt},
      {"spine", 0, {0.0f, 0.2f, 0.0f}, std::nullopt},
      {"head", 1, {0.0f, 0.3f, 0.05f}, std::nullopt},
      {"leg", 0, {0.1f, -0.1f, 0.0f}, std::nullopt},
  };
  s.end_sites = {{2, {0.0f, 0.1f, 0.0f}}};
  return s;
}

// The status must be kInvalidArgument and mention `needle`.
void ExpectInvalid(const Skeleton& s, const std::string& needle) {
  const Status status = s.Validate();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << status.ToString();
  EXPECT_NE(status.message().find(needle), std::string::npos)
      << "message '" << status.message() << "' should mention '" << needle << "'";
}

TEST(SkeletonTest, ValidSkeletonPasses) {
  const Skeleton s = MakeSkeleton();
  EXPECT_TRUE(s.Validate().ok()) << s.Validate().ToString();
  EXPECT_EQ(s.joint_count(), 4);
}

TEST(SkeletonTest, ValidateRejectsNoJoints) {
  Skeleton s;
  EXPECT_EQ(s.Validate().code(), StatusCode::kInvalidArgument);
}

TEST(SkeletonTest, ValidateRejectsEmptyName) {
  Skeleton s = MakeSkeleton();
  s.joints[2].name = "";
  EXPECT_EQ(s.Validate().code(), StatusCode::kInvalidArgument);
}

TEST(SkeletonTest, ValidateRejectsDuplicateName) {
  Skeleton s = MakeSkeleton();
  s.joints[3].name = "spine";
  ExpectInvalid(s, "spine");
}

TEST(SkeletonTest, ValidateRejectsParentAfterChild) {
  Skeleton s = MakeSkeleton();
  s.joints[1].parent = 2;  // spine's parent listed after it
  ExpectInvalid(s, "spine");
  s.joints[1].parent = 1;  // its own parent
  ExpectInvalid(s, "spine");
  s.joints[1].parent = 17;  // no such joint
  ExpectInvalid(s, "spine");
}

TEST(SkeletonTest, ValidateRejectsSecondRoot) {
  Skeleton s = MakeSkeleton();
  s.joints[3].parent = -1;
  ExpectInvalid(s, "leg");
}

TEST(SkeletonTest, ValidateRejectsRootWithParent) {
  Skeleton s = MakeSkeleton();
  s.joints[0].parent = 0;
  ExpectInvalid(s, "hips");
}

TEST(SkeletonTest, ValidateRejectsBadEndSiteParent) {
  Skeleton s = MakeSkeleton();
  s.end_sites[0].parent = 4;  // one past the last joint
  EXPECT_EQ(s.Validate().code(), StatusCode::kInvalidArgument);
  s.end_sites[0].parent = -1;
  EXPECT_EQ(s.Validate().code(), StatusCode::kInvalidArgument);
  s.end_sites[0].parent = 3;  // the last joint is fine
  EXPECT_TRUE(s.Validate().ok());
}

TEST(SkeletonTest, ValidateRejectsNonFiniteOffset) {
  Skeleton s = MakeSkeleton();
  s.joints[2].offset.y = std::numeric_limits<float>::quiet_NaN();
  ExpectInvalid(s, "head");
  s.joints[2].offset.y = std::numeric_limits<float>::infinity();
  ExpectInvalid(s, "head");
}

TEST(SkeletonTest, ValidateChecksLimits) {
  Skeleton s = MakeSkeleton();
  s.joints[2].limits = JointLimits{EulerOrder::kZXY, {-1.0f, -0.5f, 0.2f}, {1.0f, 0.5f, 0.2f}};
  EXPECT_TRUE(s.Validate().ok()) << "min == max is a fixed axis, which is allowed";
  s.joints[2].limits->min[1] = 0.6f;  // min > max on the second axis
  ExpectInvalid(s, "head");
  s.joints[2].limits->min[1] = std::numeric_limits<float>::quiet_NaN();
  ExpectInvalid(s, "head");
}

TEST(SkeletonTest, ValidateRejectsNonPositiveUnitScale) {
  Skeleton s = MakeSkeleton();
  for (float scale : {0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(),
                      std::numeric_limits<float>::infinity()}) {
    s.unit_scale = scale;
    EXPECT_EQ(s.Validate().code(), StatusCode::kInvalidArgument) << "unit_scale " << scale;
  }
  s.unit_scale = 0.01f;
  EXPECT_TRUE(s.Validate().ok());
}

TEST(SkeletonTest, FindJoint) {
  const Skeleton s = MakeSkeleton();
  EXPECT_EQ(s.FindJoint("hips"), 0);
  EXPECT_EQ(s.FindJoint("head"), 2);
  EXPECT_EQ(s.FindJoint("leg"), 3);
  EXPECT_EQ(s.FindJoint("Head"), -1);  // case matters
  EXPECT_EQ(s.FindJoint(""), -1);
  EXPECT_EQ(s.FindJoint("arm"), -1);
}

TEST(SkeletonTest, SameStructureIsReflexiveAndIgnoresLabelAndLimits) {
  const Skeleton a = MakeSkeleton();
  EXPECT_TRUE(a.SameStructure(a, 0.0f));
  Skeleton b = MakeSkeleton();
  b.name = "another file";
  b.id = 42;
  EXPECT_TRUE(a.SameStructure(b, 1e-5f));
}

TEST(SkeletonTest, SameStructureWithinAndOutsideTolerance) {
  const Skeleton a = MakeSkeleton();
  Skeleton b = MakeSkeleton();
  b.joints[2].offset.z += 0.0005f;  // half a millimetre
  EXPECT_TRUE(a.SameStructure(b, 0.001f));
  EXPECT_TRUE(b.SameStructure(a, 0.001f));
  EXPECT_FALSE(a.SameStructure(b, 0.0001f));
  EXPECT_FALSE(b.SameStructure(a, 0.0001f));

  Skeleton c = MakeSkeleton();
  c.end_sites[0].offset.x -= 0.0005f;
  EXPECT_TRUE(a.SameStructure(c, 0.001f));
  EXPECT_FALSE(a.SameStructure(c, 0.0001f));

  Skeleton root_moved = MakeSkeleton();
  root_moved.joints[0].offset.y += 0.01f;
  EXPECT_FALSE(a.SameStructure(root_moved, 0.001f));
}

TEST(SkeletonTest, SameStructureDetectsDifferentNamesParentsAndEndSites) {
  const Skeleton a = MakeSkeleton();

  Skeleton renamed = MakeSkeleton();
  renamed.joints[3].name = "left_leg";
  EXPECT_FALSE(a.SameStructure(renamed, 1.0f));

  Skeleton reparented = MakeSkeleton();
  reparented.joints[3].parent = 1;  // leg under spine instead of hips, same offsets
  EXPECT_FALSE(a.SameStructure(reparented, 1.0f));

  Skeleton more_joints = MakeSkeleton();
  more_joints.joints.push_back({"foot", 3, {0.0f, -0.4f, 0.0f}, std::nullopt});
  EXPECT_FALSE(a.SameStructure(more_joints, 1.0f));
  EXPECT_FALSE(more_joints.SameStructure(a, 1.0f));

  Skeleton site_moved = MakeSkeleton();
  site_moved.end_sites[0].parent = 3;
  EXPECT_FALSE(a.SameStructure(site_moved, 1.0f));

  Skeleton no_sites = MakeSkeleton();
  no_sites.end_sites.clear();
  EXPECT_FALSE(a.SameStructure(no_sites, 1.0f));
  EXPECT_FALSE(no_sites.SameStructure(a, 1.0f));

  Skeleton extra_site = MakeSkeleton();
  extra_site.end_sites.push_back({3, {0.0f, 0.0f, 0.1f}});
  EXPECT_FALSE(a.SameStructure(extra_site, 1.0f));
}

}  // namespace
}  // namespace motionkb
