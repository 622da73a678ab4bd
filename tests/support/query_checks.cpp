#include "tests/support/query_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>
#include <string>
#include <vector>

#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "motion/rotation_spline.h"
#include "query/motion_quality.h"
#include "query/retime.h"
#include "query/transition.h"

namespace motionkb::testing {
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

}  // namespace

std::unique_ptr<PreparedSource> PrepareSource(const Skeleton& skeleton, const Clip& clip) {
  auto s = std::make_unique<PreparedSource>();
  s->skeleton = skeleton;
  s->clip = clip;
  s->feet = DetectFeet(s->skeleton);
  EXPECT_TRUE(AnalyzeClip(s->skeleton, s->clip, s->feet, {}, &s->analysis).ok());
  auto p = PrepareCycle(CycleSource{&s->clip, &s->skeleton, &s->analysis,
                                    static_cast<int>(s->analysis.cycles.size()) / 2, s->feet});
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  if (p.ok()) s->cycle = std::move(p).value();
  return s;
}

ClipAnalysis Analyze(const Skeleton& skeleton, const Clip& clip) {
  ClipAnalysis analysis;
  EXPECT_TRUE(AnalyzeClip(skeleton, clip, DetectFeet(skeleton), AnalysisOptions{}, &analysis).ok());
  return analysis;
}

int LeftOnsetAfter(const ClipAnalysis& analysis, double seconds) {
  for (const FootContact& c : analysis.contacts) {
    if (c.foot == Side::kLeft && c.step && c.first >= seconds * analysis.fps) return c.first;
  }
  return -1;
}

int LeftOnsetAfter(const Skeleton& skeleton, const Clip& clip, double seconds) {
  return LeftOnsetAfter(Analyze(skeleton, clip), seconds);
}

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

void ExpectPerContactSkateBound(const Skeleton& skeleton, const Clip& a, const Clip& b,
                                const std::string& label) {
  const int i = LeftOnsetAfter(skeleton, a, 1.5), j = LeftOnsetAfter(skeleton, b, 1.0);
  ASSERT_GE(i, 0) << label;
  ASSERT_GE(j, 0) << label;
  auto qa = MeasureMotionQuality(skeleton, a), qb = MeasureMotionQuality(skeleton, b);
  ASSERT_TRUE(qa.ok() && qb.ok()) << label;
  const double worst_mean = std::max(qa->skate.mean_cm, qb->skate.mean_cm);
  const double worst_max = std::max(qa->skate.max_cm, qb->skate.max_cm);
  for (TransitionMethod method : {TransitionMethod::kCrossfade, TransitionMethod::kInertialize}) {
    TransitionOptions options;
    options.method = method;
    TransitionInfo info;
    auto out = Transition(a, i, b, j, skeleton, options, &info);
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    options.plant_feet = false;
    auto raw = Transition(a, i, b, j, skeleton, options);
    ASSERT_TRUE(raw.ok());
    auto q = MeasureMotionQuality(skeleton, *out), q_raw = MeasureMotionQuality(skeleton, *raw);
    ASSERT_TRUE(q.ok() && q_raw.ok());
    std::printf(
        "%s %s: skate per contact mean %.2f max %.2f cm (unplanted %.2f / %.2f; sources' worst "
        "%.2f / %.2f), %d contacts planted\n",
        label.c_str(), TransitionMethodName(method), q->skate.mean_cm, q->skate.max_cm,
        q_raw->skate.mean_cm, q_raw->skate.max_cm, worst_mean, worst_max, info.planted_contacts);
    EXPECT_GE(info.planted_contacts, 1) << label;
    EXPECT_LE(q->skate.max_cm, worst_max + 1.0) << label << " " << TransitionMethodName(method);
    EXPECT_LE(q->skate.mean_cm, worst_mean + 1.0) << label << " " << TransitionMethodName(method);
    EXPECT_TRUE(q->continuity.finite);
    EXPECT_EQ(out->frame_count(), raw->frame_count());
  }
}

void ExpectTransitionSkateBound(const Skeleton& skeleton, const Clip& a, const Clip& b,
                                const char* label) {
  const ClipAnalysis analysis_a = Analyze(skeleton, a), analysis_b = Analyze(skeleton, b);
  const int i = LeftOnsetAfter(analysis_a, 1.5), j = LeftOnsetAfter(analysis_b, 1.0);
  ASSERT_GE(i, 0) << label;
  ASSERT_GE(j, 0) << label;
  auto qa = MeasureMotionQuality(skeleton, a), qb = MeasureMotionQuality(skeleton, b);
  ASSERT_TRUE(qa.ok() && qb.ok());
  const double worst = std::max(qa->skate.mean_cm, qb->skate.mean_cm);
  for (TransitionMethod method : {TransitionMethod::kCrossfade, TransitionMethod::kInertialize}) {
    TransitionOptions options;
    options.method = method;
    options.duration = 0.4;
    TransitionInfo info;
    auto out = Transition(a, i, b, j, skeleton, options, &info);
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    auto q = MeasureMotionQuality(skeleton, *out);
    ASSERT_TRUE(q.ok()) << q.status().ToString();
    // The contacts that overlap the transition itself (and a few frames after it).
    const ClipAnalysis analysis_out = Analyze(skeleton, *out);
    auto window =
        MeasureFootSkate(skeleton, *out, DetectFeet(skeleton), analysis_out, info.switch_frame,
                         info.switch_frame + info.transition_frames + 5);
    ASSERT_TRUE(window.ok()) << window.status().ToString();
    std::printf(
        "%s %s (A@%d B@%d): skate mean %.2f max %.2f p95 %.2f cm per contact over %d "
        "contacts (transition window: %d contacts, mean %.2f max %.2f); sources mean "
        "%.2f / %.2f max %.2f / %.2f; max rotation step %.3f rad, %d flips\n",
        label, TransitionMethodName(method), i, j, q->skate.mean_cm, q->skate.max_cm,
        q->skate.p95_cm, q->skate.contacts, window->contacts, window->mean_cm, window->max_cm,
        qa->skate.mean_cm, qb->skate.mean_cm, qa->skate.max_cm, qb->skate.max_cm,
        q->continuity.max_step_rad, q->continuity.sign_flips);
    EXPECT_LE(q->skate.mean_cm, worst + 1.0) << label << " " << TransitionMethodName(method);
    EXPECT_TRUE(q->continuity.finite);
  }
}

}  // namespace motionkb::testing
