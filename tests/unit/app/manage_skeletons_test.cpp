// app/manage_skeletons.h over a real library file: naming a skeleton, reading it with its clip
// count, renaming it, and setting its joint limits (whole or one axis at a time).

#include "app/manage_skeletons.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <numbers>

#include "tests/support/small_library.h"

namespace motionkb {
namespace {

using nlohmann::json;
using ManageSkeletonsTest = testing::SmallLibraryTest;

constexpr float kPi = std::numbers::pi_v<float>;

TEST_F(ManageSkeletonsTest, FindSkeletonTakesAnIdANameOrAClip) {
  const int64_t id = Clip("walk").skeleton_id;
  for (const std::string& target :
       {"#" + std::to_string(id), std::to_string(id), std::string("walk"), std::string("Hips")}) {
    auto found = FindSkeleton(*library_, target);
    ASSERT_TRUE(found.ok()) << target << ": " << found.status().ToString();
    EXPECT_EQ(*found, id) << target;
  }
  auto missing = FindSkeleton(*library_, "#42");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.status().message(), "skeleton #42 does not exist");
  EXPECT_EQ(FindSkeleton(*library_, "nobody").status().message(),
            "no skeleton or clip is named 'nobody'");
}

TEST_F(ManageSkeletonsTest, TheRecordCountsItsClipsAndListsShowEveryOne) {
  const int64_t id = Clip("walk").skeleton_id;
  auto record = GetSkeletonRecord(*library_, id);
  ASSERT_TRUE(record.ok()) << record.status().ToString();
  EXPECT_EQ(record->clip_count, 2);
  EXPECT_EQ(record->skeleton.joint_count(), 3);
  EXPECT_EQ(GetSkeletonRecord(*library_, id + 10).status().code(), StatusCode::kNotFound);
  auto list = library_->ListSkeletons();
  ASSERT_TRUE(list.ok());
  const json view = SkeletonListJson(*list);
  ASSERT_EQ(view.size(), 1u);
  EXPECT_EQ(view[0]["id"], id);
  EXPECT_EQ(view[0]["clip_count"], 2);
  EXPECT_EQ(view[0]["joint_count"], 3);
}

TEST_F(ManageSkeletonsTest, RenameSaysWhatItWasAndRefusesBadNames) {
  const int64_t id = Clip("walk").skeleton_id;
  auto renamed = RenameSkeleton(*library_, id, "body");
  ASSERT_TRUE(renamed.ok()) << renamed.status().ToString();
  EXPECT_EQ(renamed->previous_name, "Hips");
  EXPECT_EQ(renamed->after.skeleton.name, "body");
  EXPECT_EQ(renamed->after.clip_count, 2);
  EXPECT_EQ(SkeletonRenamedJson(*renamed),
            (json{{"id", id}, {"name", "body"}, {"previous_name", "Hips"}}));
  auto empty = RenameSkeleton(*library_, id, "");
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument);
  auto missing = RenameSkeleton(*library_, id + 10, "x");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.status().message(), "skeleton #" + std::to_string(id + 10) + " does not exist");
  auto still = library_->GetSkeleton(id);
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(still->name, "body");
}

TEST_F(ManageSkeletonsTest, SetJointLimitsNamesAJointTheSkeletonLacksAndChangesNothing) {
  const int64_t id = Clip("walk").skeleton_id;
  const JointLimits bend{EulerOrder::kZXY, glm::vec3(-0.5f, -0.2f, -0.1f),
                         glm::vec3(0.5f, 0.2f, 0.1f)};
  std::string unknown;
  auto refused = SetJointLimits(*library_, id, {{"Spine", bend}, {"Tail", std::nullopt}}, &unknown);
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(refused.status().message(), "skeleton #" + std::to_string(id) + " has no joint 'Tail'");
  EXPECT_EQ(unknown, "Tail");
  auto before = library_->GetSkeleton(id);
  ASSERT_TRUE(before.ok());
  EXPECT_FALSE(before->joints[1].limits.has_value()) << "nothing was changed";

  auto set = SetJointLimits(*library_, id, {{"Spine", bend}});
  ASSERT_TRUE(set.ok()) << set.status().ToString();
  ASSERT_TRUE(set->skeleton.joints[1].limits.has_value());
  EXPECT_FLOAT_EQ(set->skeleton.joints[1].limits->min[0], -0.5f);
  EXPECT_EQ(set->clip_count, 2);
  const json view = JointLimitsJson(set->skeleton);
  EXPECT_EQ(view["skeleton"]["id"], id);
  EXPECT_EQ(view["joints"][1]["name"], "Spine");
  EXPECT_EQ(view["joints"][1]["limits"]["order"], "ZXY");
  EXPECT_TRUE(view["joints"][2]["limits"].is_null());
  auto cleared = SetJointLimits(*library_, id, {{"Spine", std::nullopt}});
  ASSERT_TRUE(cleared.ok());
  EXPECT_FALSE(cleared->skeleton.joints[1].limits.has_value());
}

TEST(WithAxisRange, SetsOneAxisAndKeepsTheOthers) {
  // No limits yet: free in ZXY, then x (slot 1 of ZXY) narrowed.
  auto fresh = WithAxisRange(std::nullopt, 0, -0.5f, 0.25f, std::nullopt);
  ASSERT_TRUE(fresh.ok());
  EXPECT_EQ(fresh->order, EulerOrder::kZXY);
  EXPECT_FLOAT_EQ(fresh->min[1], -0.5f);
  EXPECT_FLOAT_EQ(fresh->max[1], 0.25f);
  EXPECT_FLOAT_EQ(fresh->min[0], -kPi);
  EXPECT_FLOAT_EQ(fresh->max[2], kPi);
  // Then z (slot 0) of the same limits; x stays.
  auto both = WithAxisRange(*fresh, 2, -0.1f, 0.1f, EulerOrder::kZXY);
  ASSERT_TRUE(both.ok());
  EXPECT_FLOAT_EQ(both->min[0], -0.1f);
  EXPECT_FLOAT_EQ(both->min[1], -0.5f);
  // Another order than the joint's limits have is refused, naming both.
  auto other = WithAxisRange(*fresh, 1, 0.0f, 0.1f, EulerOrder::kXYZ);
  EXPECT_EQ(other.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(other.status().message(), "has limits in order ZXY, not XYZ");
  EXPECT_EQ(WithAxisRange(std::nullopt, 3, 0.0f, 0.1f, std::nullopt).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace motionkb
