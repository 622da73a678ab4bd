// Foot planting (query/foot_planting.h): a sliding synthetic foot held still, targets followed,
// weights choosing the held position, only the leg's joints touched, the fade around a contact,
// the heel-lift rule, and bad contacts named. The heel-to-toe roll of an authored walk is in
// tests/sample_library_test.cpp.

#include "query/foot_planting.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "motion/clip_analysis.h"
#include "motion/forward_kinematics.h"
#include "query/motion_quality.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

using testing::GaitSpec;
using testing::MakeGait;

std::vector<JointTransform> World(const Skeleton& skeleton, const Clip& clip) {
  std::vector<JointTransform> world(static_cast<size_t>(clip.frame_count()) * clip.joint_count);
  EXPECT_TRUE(ComputeWorldPoses(skeleton, clip, world).ok());
  return world;
}

// A synthetic walk whose root slides 0.5 mm per frame: every contact skates (about a
// centimetre; more would take the synthetic legs, nearly straight at the contacts' ends, out of
// reach).
struct Sliding {
  testing::SyntheticGait gait;
  SkeletonFeet feet;
  ClipAnalysis analysis;  // of the clean walk
  Clip clip;              // sliding
};

Sliding MakeSliding() {
  Sliding s;
  s.gait = MakeGait(GaitSpec{});
  s.feet = DetectFeet(s.gait.skeleton);
  EXPECT_TRUE(AnalyzeClip(s.gait.skeleton, s.gait.clip, s.feet, {}, &s.analysis).ok());
  s.clip = s.gait.clip;
  for (int f = 0; f < s.clip.frame_count(); ++f) {
    s.clip.root_positions[f] += glm::vec3(0.0003f * f, 0.0f, 0.0004f * f);
  }
  return s;
}

PlantContact Contact(Side foot, int first, int last, int toe_from = -1) {
  PlantContact c;
  c.foot = foot;
  c.first = first;
  c.last = last;
  c.toe_from = toe_from;
  return c;
}

std::vector<PlantContact> Contacts(const ClipAnalysis& analysis) {
  std::vector<PlantContact> contacts;
  for (const FootContact& c : analysis.contacts)
    contacts.push_back(Contact(c.foot, c.first, c.last));
  return contacts;
}

bool IsLegJoint(const SkeletonFeet& feet, const Skeleton& skeleton, int joint) {
  for (const LegJoints* leg : {&feet.left, &feet.right}) {
    if (joint == leg->hip || joint == leg->foot || joint == skeleton.joints[leg->foot].parent) {
      return true;
    }
  }
  return false;
}

TEST(FootPlantingTest, HoldsASlidingFootStillDuringEachContact) {
  Sliding s = MakeSliding();
  const Skeleton& skeleton = s.gait.skeleton;
  auto before = MeasureFootSkate(skeleton, s.clip, s.feet, s.analysis);
  ASSERT_TRUE(before.ok());
  ASSERT_GT(before->mean_cm, 0.5) << "the sliding walk should skate";
  Clip planted = s.clip;
  ASSERT_TRUE(PlantFeet(skeleton, s.feet, Contacts(s.analysis), {}, &planted).ok());
  auto after = MeasureFootSkate(skeleton, planted, s.feet, s.analysis);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after->contacts, before->contacts);
  // Exact where the leg reaches; the synthetic legs are straight at some contacts' ends, where
  // the reach clamp leaves a fraction of a millimetre.
  EXPECT_LT(after->mean_cm, 0.01);
  EXPECT_LT(after->max_cm, 0.05) << "mean " << after->mean_cm;
  // Only hips, knees and ankles change; roots and every other joint are as they were.
  const int joints = skeleton.joint_count();
  for (int f = 0; f < planted.frame_count(); ++f) {
    EXPECT_EQ(planted.root_positions[f], s.clip.root_positions[f]);
    for (int j = 0; j < joints; ++j) {
      if (IsLegJoint(s.feet, skeleton, j)) continue;
      const size_t k = static_cast<size_t>(f) * joints + j;
      EXPECT_EQ(planted.rotations[k], s.clip.rotations[k]) << "frame " << f << " joint " << j;
    }
  }
  // Heights are the clip's own (the ankle is moved in the floor plane only) but for the reach
  // clamp.
  const auto w0 = World(skeleton, s.clip), w1 = World(skeleton, planted);
  for (int f = 0; f < planted.frame_count(); ++f) {
    const size_t k = static_cast<size_t>(f) * joints + s.feet.left.foot;
    EXPECT_NEAR(w1[k].position.y, w0[k].position.y, 1e-3) << "frame " << f;
    // The foot keeps its world orientation.
    EXPECT_GT(std::abs(glm::dot(w1[k].rotation, w0[k].rotation)), 1.0f - 1e-5f) << f;
  }
}

TEST(FootPlantingTest, FollowsGivenTargetsAndFadesAroundTheContact) {
  Sliding s = MakeSliding();
  const Skeleton& skeleton = s.gait.skeleton;
  const int joints = skeleton.joint_count();
  FootContact chosen;
  for (const FootContact& c : s.analysis.contacts) {
    if (c.foot == Side::kLeft && c.first > 10) {
      chosen = c;
      break;
    }
  }
  ASSERT_GT(chosen.last, chosen.first + 5);
  const auto w0 = World(skeleton, s.clip);
  auto ankle = [&](const std::vector<JointTransform>& w, int f) {
    return w[static_cast<size_t>(f) * joints + s.feet.left.foot].position;
  };
  // A wavy track near where the foot is.
  PlantContact contact = Contact(Side::kLeft, chosen.first, chosen.last, chosen.last + 1);
  for (int f = chosen.first; f <= chosen.last; ++f) {
    const glm::vec3 p = ankle(w0, chosen.first);
    contact.targets.push_back({p.x + 0.02f * std::sin(0.5f * f), p.z + 0.01f * (f - chosen.first)});
  }
  Clip planted = s.clip;
  PlantOptions options;
  options.ramp_frames = 3;
  ASSERT_TRUE(
      PlantFeet(skeleton, s.feet, std::vector<PlantContact>{contact}, options, &planted).ok());
  const auto w1 = World(skeleton, planted);
  for (int f = chosen.first; f <= chosen.last; ++f) {
    const glm::vec2& t = contact.targets[f - chosen.first];
    EXPECT_NEAR(ankle(w1, f).x, t.x, 1e-4) << "frame " << f;
    EXPECT_NEAR(ankle(w1, f).z, t.y, 1e-4) << "frame " << f;
  }
  // The correction fades linearly over the ramp frames and stops after them.
  const glm::vec3 edge = ankle(w1, chosen.last) - ankle(w0, chosen.last);
  for (int r = 1; r <= options.ramp_frames + 2; ++r) {
    const float k = std::max(0.0f, 1.0f - static_cast<float>(r) / (options.ramp_frames + 1));
    const glm::vec3 moved = ankle(w1, chosen.last + r) - ankle(w0, chosen.last + r);
    EXPECT_NEAR(moved.x, k * edge.x, 1e-4) << "ramp frame " << r;
    EXPECT_NEAR(moved.z, k * edge.z, 1e-4) << "ramp frame " << r;
  }
  for (int f = 0; f < chosen.first - options.ramp_frames; ++f) {
    for (int j = 0; j < joints; ++j) {
      const size_t k = static_cast<size_t>(f) * joints + j;
      EXPECT_EQ(planted.rotations[k], s.clip.rotations[k]) << "frame " << f << " joint " << j;
    }
  }
}

TEST(FootPlantingTest, WeightsChooseWhereTheFootIsHeld) {
  Sliding s = MakeSliding();
  const Skeleton& skeleton = s.gait.skeleton;
  const int joints = skeleton.joint_count();
  const FootContact& c = s.analysis.contacts[2];
  const int ankle_joint = c.foot == Side::kLeft ? s.feet.left.foot : s.feet.right.foot;
  PlantContact contact = Contact(c.foot, c.first, c.last);
  contact.weights.assign(c.last - c.first + 1, 0.0f);
  contact.weights.back() = 1.0f;  // held where the foot is at the contact's last frame
  Clip planted = s.clip;
  ASSERT_TRUE(PlantFeet(skeleton, s.feet, std::vector<PlantContact>{contact}, {}, &planted).ok());
  const auto w0 = World(skeleton, s.clip), w1 = World(skeleton, planted);
  const glm::vec3 held = w0[static_cast<size_t>(c.last) * joints + ankle_joint].position;
  for (int f = c.first; f <= c.last; ++f) {
    const glm::vec3 p = w1[static_cast<size_t>(f) * joints + ankle_joint].position;
    EXPECT_NEAR(p.x, held.x, 1e-4) << f;
    EXPECT_NEAR(p.z, held.z, 1e-4) << f;
  }
}

TEST(FootPlantingTest, RejectsBadContactsNamingThem) {
  Sliding s = MakeSliding();
  const Skeleton& skeleton = s.gait.skeleton;
  const int n = s.clip.frame_count();
  auto message = [&](const PlantContact& c) {
    Clip clip = s.clip;
    const Status status = PlantFeet(skeleton, s.feet, std::vector<PlantContact>{c}, {}, &clip);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    return status.message();
  };
  EXPECT_NE(message(Contact(Side::kRight, n - 3, n + 2)).find("contact 0 (right foot, frames"),
            std::string::npos);
  EXPECT_NE(message(Contact(Side::kLeft, 5, 3)).find("is outside clip"), std::string::npos);
  EXPECT_NE(message(Contact(Side::kLeft, 5, 9, 4)).find("toe_from 4"), std::string::npos);
  PlantContact targets = Contact(Side::kLeft, 5, 9);
  targets.targets.resize(3);
  EXPECT_NE(message(targets).find("3 targets"), std::string::npos);
  PlantContact weights = Contact(Side::kLeft, 5, 9);
  weights.weights.assign(5, 0.0f);
  EXPECT_NE(message(weights).find("weights"), std::string::npos);
  weights.weights[1] = -1.0f;
  EXPECT_NE(message(weights).find("weights"), std::string::npos);
  // No feet, and a clip of another shape.
  Clip clip = s.clip;
  EXPECT_FALSE(PlantFeet(skeleton, SkeletonFeet{}, Contacts(s.analysis), {}, &clip).ok());
  clip.rotations.pop_back();
  EXPECT_FALSE(PlantFeet(skeleton, s.feet, Contacts(s.analysis), {}, &clip).ok());
}

// The knee's pace (PlantOptions::max_knee_step). Targets 10 cm further from the hip from the
// middle of a contact on take the leg out of reach as it trails behind the body, and without
// the limit its knee straightens at once (the IK's singular point, as a backward walk's leg
// reaching back straight as its toe lands); with it the knee's angle moves no faster than the
// clip's own plus the limit, and the frames the limit leaves alone are planted as before.
TEST(FootPlantingTest, AKneeStraightensNoFasterThanItsOwnPaceAndTheLimit) {
  Sliding s = MakeSliding();
  const Skeleton& skeleton = s.gait.skeleton;
  const int joints = skeleton.joint_count();
  const int hip = s.feet.left.hip, ankle = s.feet.left.foot;
  const int knee = skeleton.joints[ankle].parent;
  FootContact chosen;
  for (const FootContact& c : s.analysis.contacts) {
    if (c.foot == Side::kLeft && c.first > 10 && c.last - c.first >= 16) {
      chosen = c;
      break;
    }
  }
  ASSERT_GE(chosen.last - chosen.first, 16);
  const int jump = (chosen.first + chosen.last) / 2;
  const auto w0 = World(skeleton, s.clip);
  auto at = [&](const std::vector<JointTransform>& w, int f, int joint) {
    return w[static_cast<size_t>(f) * joints + joint].position;
  };
  PlantContact contact = Contact(Side::kLeft, chosen.first, chosen.last, chosen.last + 1);
  for (int f = chosen.first; f <= chosen.last; ++f) {
    const glm::vec3 a = at(w0, f, ankle);
    glm::vec2 away(a.x - at(w0, f, hip).x, a.z - at(w0, f, hip).z);
    away = glm::length(away) > 1e-6f ? glm::normalize(away) : glm::vec2(0.0f, 1.0f);
    contact.targets.push_back(glm::vec2(a.x, a.z) + (f >= jump ? 0.1f : 0.0f) * away);
  }
  // The angle at the knee between thigh and shin (pi: straight), from the posed joints: the
  // synthetic legs bend by their bones' animated translations as well as by rotations.
  auto knee_angle = [&](const std::vector<JointTransform>& w, int f) {
    const glm::dvec3 u = glm::dvec3(at(w, f, hip) - at(w, f, knee));
    const glm::dvec3 v = glm::dvec3(at(w, f, ankle) - at(w, f, knee));
    return std::acos(std::clamp(glm::dot(glm::normalize(u), glm::normalize(v)), -1.0, 1.0));
  };
  const std::vector<PlantContact> contacts{contact};
  PlantOptions unlimited;
  unlimited.max_knee_step = 0.0f;
  Clip snapped = s.clip, paced = s.clip;
  ASSERT_TRUE(PlantFeet(skeleton, s.feet, contacts, unlimited, &snapped).ok());
  const PlantOptions options;
  ASSERT_TRUE(PlantFeet(skeleton, s.feet, contacts, options, &paced).ok());
  const auto w1 = World(skeleton, snapped), w2 = World(skeleton, paced);
  double snapped_excess = 0.0;
  int touched = 0;
  for (int f = chosen.first - options.ramp_frames; f <= chosen.last + options.ramp_frames; ++f) {
    const double own = std::abs(knee_angle(w0, f) - knee_angle(w0, f - 1));
    snapped_excess =
        std::max(snapped_excess, std::abs(knee_angle(w1, f) - knee_angle(w1, f - 1)) - own);
    EXPECT_LE(std::abs(knee_angle(w2, f) - knee_angle(w2, f - 1)),
              own + options.max_knee_step + 1e-3)
        << "frame " << f;
    if (std::abs(knee_angle(w2, f) - knee_angle(w1, f)) > 1e-4) {
      ++touched;
      // Held back, the ankle falls short of where the unlimited IK put it, by centimetres.
      EXPECT_LT(glm::distance(at(w2, f, ankle), at(w1, f, ankle)), 0.05f) << "frame " << f;
    } else {
      EXPECT_LT(glm::distance(at(w2, f, ankle), at(w1, f, ankle)), 1e-4f) << "frame " << f;
    }
  }
  EXPECT_GT(snapped_excess, 1.5 * options.max_knee_step) << "the leg should snap straight";
  EXPECT_GE(touched, 1);
  EXPECT_LE(touched, 8) << "the limit should touch only the frames around the snap";
  // A negative limit is refused.
  PlantOptions negative;
  negative.max_knee_step = -0.1f;
  Clip clip = s.clip;
  EXPECT_EQ(PlantFeet(skeleton, s.feet, contacts, negative, &clip).code(),
            StatusCode::kInvalidArgument);
}

TEST(HeelLiftFrameTest, TheFirstFrameAfterTheLowestThatRisesMoreThanTheLift) {
  // Heel strike (coming down), flat, then rolling up onto the toe.
  const std::vector<float> heights = {0.10f, 0.08f, 0.07f, 0.070f, 0.071f, 0.079f, 0.085f, 0.1f};
  EXPECT_EQ(HeelLiftFrame(heights, 0, 7, 0.01f), 6);
  EXPECT_EQ(HeelLiftFrame(heights, 0, 7, 0.005f), 5);
  // Higher before the lowest frame does not count; never rising: last + 1.
  EXPECT_EQ(HeelLiftFrame(heights, 0, 4, 0.01f), 5);
  EXPECT_EQ(HeelLiftFrame(heights, 2, 7, 0.1f), 8);
  // A range outside the heights: last + 1.
  EXPECT_EQ(HeelLiftFrame(heights, 3, 12, 0.01f), 13);
}

}  // namespace
}  // namespace motionkb
