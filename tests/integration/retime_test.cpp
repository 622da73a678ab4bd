// Retiming (query/retime.h): the same path over a new duration, ends kept, source frames hit
// where output frames land on them, and no foot sliding beyond the source's (synthetic gait
// and a Bandai walk).
#include "query/retime.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>
#include <string>
#include <vector>

#include "importers/bvh_reader.h"
#include "motion/bspline.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "motion/rotation_spline.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

double AngleBetween(const glm::quat& a, const glm::quat& b) {
  return 2.0 * glm::length(QuatLog(glm::conjugate(glm::dquat(a)) * glm::dquat(b)));
}

struct Skate {
  double metres = 0.0;   // horizontal ankle travel during contacts, both feet
  double planted = 0.0;  // travel of the planted point: per frame step the smaller of the
                         // ankle's and the toe's (as query/motion_quality.h measures)
  int contacts = 0;
  int contact_frames = 0;
};

// Foot skate: for every contact, the ankle's floor-plane travel from the contact's first frame
// to its last. The contacts are AnalyzeClip's on `reference` (the source clip), their frames
// scaled by `frame_scale` into `clip`'s timeline (rounded inward): the same phases of the gait
// are compared. (The analysis of the retimed clip itself would find longer contacts when
// slower, because its contact thresholds are speeds, and so count swing as sliding.)
Skate MeasureSkate(const Skeleton& skeleton, const Clip& clip, const Clip& reference,
                   double frame_scale) {
  Skate skate;
  const SkeletonFeet feet = DetectFeet(skeleton);
  EXPECT_TRUE(feet.found()) << feet.note;
  ClipAnalysis analysis;
  EXPECT_TRUE(AnalyzeClip(skeleton, reference, feet, {}, &analysis).ok());
  std::vector<JointTransform> world(static_cast<size_t>(clip.frame_count()) * clip.joint_count);
  EXPECT_TRUE(ComputeWorldPoses(skeleton, clip, world).ok());
  for (const FootContact& contact : analysis.contacts) {
    const LegJoints& leg = contact.foot == Side::kLeft ? feet.left : feet.right;
    const int ankle = leg.foot;
    const int first = static_cast<int>(std::ceil(contact.first * frame_scale - 1e-9));
    const int last = std::min(static_cast<int>(std::floor(contact.last * frame_scale + 1e-9)),
                              clip.frame_count() - 1);
    ++skate.contacts;
    for (int f = first; f < last; ++f) {
      const glm::vec3 a = world[static_cast<size_t>(f) * clip.joint_count + ankle].position;
      const glm::vec3 b = world[static_cast<size_t>(f + 1) * clip.joint_count + ankle].position;
      skate.metres += std::hypot(b.x - a.x, b.z - a.z);
      const glm::vec3 ta = world[static_cast<size_t>(f) * clip.joint_count + leg.toe].position;
      const glm::vec3 tb = world[static_cast<size_t>(f + 1) * clip.joint_count + leg.toe].position;
      skate.planted +=
          std::min(std::hypot(b.x - a.x, b.z - a.z), std::hypot(tb.x - ta.x, tb.z - ta.z));
      ++skate.contact_frames;
    }
  }
  return skate;
}

// Retimes to `factor` times the duration and checks ends, landing frames and foot skate.
void ExpectRetimedWell(const Skeleton& skeleton, const Clip& source, double factor,
                       double skate_per_contact, const std::string& what) {
  const double duration = source.duration_seconds() * factor;
  auto retimed = RetimeClip(source, skeleton, duration);
  ASSERT_TRUE(retimed.ok()) << what << ": " << retimed.status().ToString();
  ASSERT_TRUE(retimed->Validate(skeleton).ok()) << what;
  EXPECT_EQ(retimed->frame_count(), static_cast<int>(std::round(duration * source.fps)) + 1);
  EXPECT_DOUBLE_EQ(retimed->fps, source.fps);
  EXPECT_EQ(retimed->name, source.name);
  const int joints = source.joint_count;
  const int last = retimed->frame_count() - 1;
  const int source_last = source.frame_count() - 1;
  // Same ends: the path's start and end point, the first and last poses.
  EXPECT_LT(glm::length(retimed->root_positions[0] - source.root_positions[0]), 1e-5f) << what;
  EXPECT_LT(glm::length(retimed->root_positions[last] - source.root_positions[source_last]), 1e-5f)
      << what;
  for (int j = 0; j < joints; ++j) {
    EXPECT_LT(AngleBetween(retimed->rotations[j], source.rotations[j]), 1e-4) << what;
    EXPECT_LT(AngleBetween(retimed->rotations[static_cast<size_t>(last) * joints + j],
                           source.rotations[static_cast<size_t>(source_last) * joints + j]),
              1e-4)
        << what << " joint " << j;
  }
  // Where an output frame lands on a source frame it shows that frame (the same path).
  int landed = 0;
  for (int g = 0; g <= last; ++g) {
    const double x = static_cast<double>(source_last) * g / last;
    const int f = static_cast<int>(std::lround(x));
    if (std::abs(x - f) > 1e-9) continue;
    ++landed;
    EXPECT_LT(glm::length(retimed->root_positions[g] - source.root_positions[f]), 1e-4f)
        << what << " frame " << g;
    for (int j = 0; j < joints; ++j) {
      EXPECT_LT(AngleBetween(retimed->rotations[static_cast<size_t>(g) * joints + j],
                             source.rotations[static_cast<size_t>(f) * joints + j]),
                1e-3)
          << what << " frame " << g << " joint " << j;
    }
  }
  EXPECT_GE(landed, 2);
  // Foot sliding: no more horizontal ankle travel during contacts than the source has.
  const Skate before = MeasureSkate(skeleton, source, source, 1.0);
  const Skate after =
      MeasureSkate(skeleton, *retimed, source, static_cast<double>(last) / source_last);
  EXPECT_GT(after.contacts, 0) << what;
  EXPECT_LE(after.metres, before.metres + skate_per_contact * before.contacts)
      << what << ": source " << before.metres << " m over " << before.contacts
      << " contacts, retimed " << after.metres << " m over " << after.contacts;
  EXPECT_LE(after.planted, before.planted + skate_per_contact * before.contacts)
      << what << ": source " << before.planted << " m, retimed " << after.planted << " m";
  std::printf(
      "%s: foot skate %.4f m over %d contacts (%d frames) -> %.4f m over %d (%d frames); "
      "planted point %.4f m -> %.4f m\n",
      what.c_str(), before.metres, before.contacts, before.contact_frames, after.metres,
      after.contacts, after.contact_frames, before.planted, after.planted);
  // Without re-planting the curves' ringing stays (the synthetic walk's feet are still, so it
  // shows there): planting is what removes it.
  RetimeOptions raw;
  raw.plant_feet = false;
  auto unplanted = RetimeClip(source, skeleton, duration, raw);
  ASSERT_TRUE(unplanted.ok());
  const Skate ringing =
      MeasureSkate(skeleton, *unplanted, source, static_cast<double>(last) / source_last);
  EXPECT_LE(after.metres, ringing.metres) << what;
  std::printf("%s: without re-planting %.4f m, planted point %.4f m\n", what.c_str(),
              ringing.metres, ringing.planted);
}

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

TEST(RetimeTest, BandaiWalkSlowerKeepsPathAndFeet) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  BvhReader reader;
  auto motion = reader.ReadFile((dir / "dataset-1_walk_active_001.bvh").string());
  ASSERT_TRUE(motion.ok()) << motion.status().ToString();
  // Captured feet slide a little already; the retimed walk may not slide more, by the ankle or
  // by the planted point.
  ExpectRetimedWell(motion->skeleton, motion->clip, 1.5, 0.0, "bandai walk_active_001 x1.5");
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
