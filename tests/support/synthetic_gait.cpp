#include "tests/support/synthetic_gait.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <numbers>

namespace motionkb::testing {
namespace {

constexpr double kPi = std::numbers::pi;

// Joint indices of the humanoid.
enum : int {
  kHips,
  kSpine,
  kChest,
  kNeck,
  kHead,
  kLeftUpLeg,
  kLeftLeg,
  kLeftFoot,
  kLeftToe,
  kRightUpLeg,
  kRightLeg,
  kRightFoot,
  kRightToe,
  kJointCount
};

constexpr double kThigh = 0.45, kShank = 0.45;  // m, before scale
constexpr double kAnkleHeight = 0.08;           // m, planted
constexpr double kToeForward = 0.14, kToeDrop = 0.05;
constexpr double kHipSide = 0.09, kHipDrop = 0.06;

glm::dvec3 Forward(double heading) { return {std::sin(heading), 0.0, std::cos(heading)}; }
glm::dvec3 LeftOf(double heading) { return {std::cos(heading), 0.0, -std::sin(heading)}; }

double Smooth(double s) { return s * s * (3.0 - 2.0 * s); }

// One foot's planned contacts: frames [on, off], where it stands and which way it points.
struct Plant {
  int on = 0, off = 0;
  glm::dvec3 at{0.0};
  double heading = 0.0;
};

// Where a foot is at frame f given its contacts (sorted, covering the clip).
void FootAt(const std::vector<Plant>& plants, int f, double lift, glm::dvec3* ankle,
            double* heading) {
  for (size_t k = 0; k < plants.size(); ++k) {
    const Plant& p = plants[k];
    if (f >= p.on && f <= p.off) {
      *ankle = p.at;
      *heading = p.heading;
      return;
    }
    if (k + 1 < plants.size() && f > p.off && f < plants[k + 1].on) {
      const Plant& q = plants[k + 1];
      const double s = static_cast<double>(f - p.off) / (q.on - p.off);
      *ankle = p.at + (q.at - p.at) * Smooth(s);
      ankle->y = kAnkleHeight + lift * std::sin(kPi * s);
      *heading = p.heading + (q.heading - p.heading) * Smooth(s);
      return;
    }
  }
  // Outside the planned contacts: stand at the nearest one.
  const Plant& p = f < plants.front().on ? plants.front() : plants.back();
  *ankle = p.at;
  *heading = p.heading;
}

// Knee of a two-bone leg from hip to ankle, bending forward; straight when over-stretched.
glm::dvec3 Knee(const glm::dvec3& hip, const glm::dvec3& ankle, double heading, double scale) {
  const glm::dvec3 mid = 0.5 * (hip + ankle);
  const double half = 0.5 * glm::length(ankle - hip);
  const double thigh = kThigh * scale;
  const double bend = half < thigh ? std::sqrt(thigh * thigh - half * half) : 0.0;
  glm::dvec3 axis = ankle - hip;
  glm::dvec3 forward = Forward(heading);
  forward -= axis * (glm::dot(forward, axis) / std::max(1e-12, glm::dot(axis, axis)));
  const double length = glm::length(forward);
  return length > 1e-9 ? mid + forward * (bend / length) : mid;
}

// Writes one frame: the pelvis at `pelvis` with yaw `pelvis_heading`, feet as given.
void WriteFrame(Clip& clip, int f, const glm::dvec3& pelvis, double pelvis_heading,
                const glm::dvec3 ankles[2], const double foot_headings[2], double scale) {
  const int joints = kJointCount;
  const size_t base = static_cast<size_t>(f) * joints;
  const glm::dquat yaw = glm::angleAxis(pelvis_heading, glm::dvec3(0.0, 1.0, 0.0));
  const glm::dquat inverse = glm::conjugate(yaw);
  clip.root_positions[f] = glm::vec3(pelvis);
  clip.rotations[base + kHips] = glm::quat(yaw);
  for (int j = 1; j < joints; ++j) clip.rotations[base + j] = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  auto set = [&](int joint, const glm::dvec3& local) {
    clip.translations[base + joint] = glm::vec3(local);
  };
  set(kHips, glm::dvec3(0.0));
  set(kSpine, glm::dvec3(0.0, 0.10, 0.0) * scale);
  set(kChest, glm::dvec3(0.0, 0.15, 0.0) * scale);
  set(kNeck, glm::dvec3(0.0, 0.20, 0.0) * scale);
  set(kHead, glm::dvec3(0.0, 0.10, 0.0) * scale);
  // Every joint below the hips has an identity local rotation, so its world rotation is the
  // pelvis's and local translations are world offsets rotated back by the pelvis yaw.
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    const int up = side == 0 ? kLeftUpLeg : kRightUpLeg;
    const glm::dvec3 hip_local = glm::dvec3(sign * kHipSide, -kHipDrop, 0.0) * scale;
    const glm::dvec3 hip = pelvis + yaw * hip_local;
    const glm::dvec3& ankle = ankles[side];
    const glm::dvec3 knee = Knee(hip, ankle, foot_headings[side], scale);
    const glm::dvec3 toe = ankle + Forward(foot_headings[side]) * (kToeForward * scale) -
                           glm::dvec3(0.0, kToeDrop * scale, 0.0);
    set(up, hip_local);
    set(up + 1, inverse * (knee - hip));
    set(up + 2, inverse * (ankle - knee));
    set(up + 3, inverse * (toe - ankle));
  }
}

Clip EmptyClip(const std::string& name, int frames, double fps) {
  Clip clip;
  clip.name = name;
  clip.fps = fps;
  clip.joint_count = kJointCount;
  clip.root_positions.resize(frames);
  clip.rotations.resize(static_cast<size_t>(frames) * kJointCount);
  clip.translations.resize(static_cast<size_t>(frames) * kJointCount);
  return clip;
}

double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

Skeleton SyntheticHumanoid(const GaitSpec& spec) {
  const float s = static_cast<float>(spec.scale);
  Skeleton skeleton;
  skeleton.name = "synthetic humanoid";
  auto add = [&](const std::string& name, int parent, glm::vec3 offset) {
    skeleton.joints.push_back({name, parent, offset * s, std::nullopt});
  };
  add("Hips", -1, {0.0f, 0.0f, 0.0f});
  add("Spine", kHips, {0.0f, 0.10f, 0.0f});
  add("Chest", kSpine, {0.0f, 0.15f, 0.0f});
  add("Neck", kChest, {0.0f, 0.20f, 0.0f});
  add("Head", kNeck, {0.0f, 0.10f, 0.0f});
  add("LeftUpLeg", kHips, {static_cast<float>(kHipSide), -static_cast<float>(kHipDrop), 0.0f});
  add("LeftLeg", kLeftUpLeg, {0.0f, -static_cast<float>(kThigh), 0.0f});
  add(spec.left_foot, kLeftLeg, {0.0f, -static_cast<float>(kShank), 0.0f});
  add(spec.left_toe, kLeftFoot,
      {0.0f, -static_cast<float>(kToeDrop), static_cast<float>(kToeForward)});
  add("RightUpLeg", kHips, {-static_cast<float>(kHipSide), -static_cast<float>(kHipDrop), 0.0f});
  add("RightLeg", kRightUpLeg, {0.0f, -static_cast<float>(kThigh), 0.0f});
  add(spec.right_foot, kRightLeg, {0.0f, -static_cast<float>(kShank), 0.0f});
  add(spec.right_toe, kRightFoot,
      {0.0f, -static_cast<float>(kToeDrop), static_cast<float>(kToeForward)});
  skeleton.end_sites.push_back({kHead, {0.0f, 0.15f * s, 0.0f}});
  return skeleton;
}

SyntheticGait MakeGait(const GaitSpec& spec) {
  SyntheticGait out;
  out.skeleton = SyntheticHumanoid(spec);
  const double scale = spec.scale;
  const double fps = spec.fps;
  const int frames = static_cast<int>(std::lround(spec.seconds * fps)) + 1;
  out.clip = EmptyClip(spec.run ? "synthetic-run" : "synthetic-walk", frames, fps);
  const double cycle = 120.0 / spec.cadence;  // seconds
  const double period = cycle * fps;          // frames
  const double duty = spec.duty > 0 ? spec.duty : (spec.run ? 0.34 : 0.62);
  const double lift = (spec.run ? 0.22 : 0.11) * scale;
  const double pelvis_height = (spec.run ? 0.90 : 0.93) * scale;
  const double v = spec.speed, w = spec.turn_rate, alpha = spec.travel_direction;
  const double psi0 = spec.initial_heading;

  // The path: heading psi(t) = psi0 + w t; travel heading psi + alpha; speed v.
  auto facing = [&](double t) { return psi0 + w * t; };
  auto path = [&](double t) {
    const double theta0 = psi0 + alpha;
    if (std::abs(w) < 1e-9) return glm::dvec3(Forward(theta0) * (v * t));
    const double theta = theta0 + w * t;
    return glm::dvec3((v / w) * (std::cos(theta0) - std::cos(theta)), 0.0,
                      (v / w) * (std::sin(theta) - std::sin(theta0)));
  };

  // Gait time tau runs at rate r(t): 1 in the steady middle, ramping up from ramp_low at the
  // start and down to it at the end. Everything below moves in gait time.
  std::vector<double> tau(frames, 0.0);
  auto rate = [&](double t) {
    if (spec.ramp_seconds <= 0.0) return 1.0;
    const double edge = std::min(t, spec.seconds - t);
    const double s = std::clamp(edge / spec.ramp_seconds, 0.0, 1.0);
    return spec.ramp_low + (1.0 - spec.ramp_low) * Smooth(s);
  };
  for (int f = 1; f < frames; ++f) {
    tau[f] = spec.ramp_seconds <= 0.0 ? f / fps : tau[f - 1] + rate((f - 0.5) / fps) / fps;
  }
  // Gait time at a (possibly outside) frame, and the frame nearest a gait time.
  auto tau_at = [&](double frame) {
    if (frame <= 0) return frame / fps * rate(0.0);
    if (frame >= frames - 1)
      return tau[frames - 1] + (frame - (frames - 1)) / fps * rate(spec.seconds);
    const int f = static_cast<int>(frame);
    return tau[f] + (frame - f) * (tau[f + 1] - tau[f]);
  };
  auto frame_at = [&](double gait_time) {
    if (gait_time <= 0) return gait_time * fps / rate(0.0);
    if (gait_time >= tau[frames - 1]) {
      return (frames - 1) + (gait_time - tau[frames - 1]) * fps / rate(spec.seconds);
    }
    const size_t k = std::upper_bound(tau.begin(), tau.end(), gait_time) - tau.begin();
    return (k - 1) + (gait_time - tau[k - 1]) / (tau[k] - tau[k - 1]);
  };

  // Contacts: the left foot lands at first_onset + k * period (gait frames), the right half a
  // cycle later.
  const double first_onset = 0.3 * period;
  std::vector<Plant> plants[2];
  std::vector<double> left_mid_times;
  for (int side = 0; side < 2; ++side) {
    const double phase = first_onset + (side == 0 ? 0.0 : 0.5 * period);
    for (int k = -3;; ++k) {
      const double onset = frame_at((phase + k * period) / fps);
      if (onset > frames + 2 * period) break;
      Plant p;
      p.on = static_cast<int>(std::lround(onset));
      p.off = static_cast<int>(std::lround(frame_at((phase + k * period + duty * period) / fps)));
      const double mid = 0.5 * (tau_at(p.on) + tau_at(p.off));
      const double sign = side == 0 ? 1.0 : -1.0;
      p.heading = facing(mid);
      p.at = path(mid) + LeftOf(p.heading) * (sign * 0.5 * spec.step_width * scale);
      p.at.y = kAnkleHeight * scale;
      plants[side].push_back(p);
      if (side == 0) left_mid_times.push_back(mid);
      std::vector<int>& onsets = side == 0 ? out.left_onsets : out.right_onsets;
      std::vector<int>& liftoffs = side == 0 ? out.left_liftoffs : out.right_liftoffs;
      if (p.on > 0 && p.on < frames) onsets.push_back(p.on);
      if (p.off > 0 && p.off < frames) liftoffs.push_back(p.off);
    }
  }
  const double left_mid = left_mid_times[3];  // k = 0

  for (int f = 0; f < frames; ++f) {
    const double t = tau[f];
    const double phase = 2.0 * kPi * (t - left_mid) / cycle;  // 0 at left mid-stance
    const double heading = facing(t);
    glm::dvec3 pelvis = path(t) + LeftOf(heading) * (spec.sway * scale * std::cos(phase));
    // Walking: highest at mid-stance; running: lowest at mid-stance.
    pelvis.y = pelvis_height + (spec.run ? -1.0 : 1.0) * spec.bob * scale * std::cos(2.0 * phase);
    const double pelvis_heading = heading + spec.yaw * std::sin(phase);
    glm::dvec3 ankles[2];
    double headings[2];
    for (int side = 0; side < 2; ++side)
      FootAt(plants[side], f, lift, &ankles[side], &headings[side]);
    WriteFrame(out.clip, f, pelvis, pelvis_heading, ankles, headings, scale);
  }

  std::vector<double> strides;
  for (int side = 0; side < 2; ++side) {
    for (size_t k = 1; k < plants[side].size(); ++k) {
      if (plants[side][k].on <= 0 || plants[side][k].on >= frames) continue;
      const glm::dvec3 d = plants[side][k].at - plants[side][k - 1].at;
      strides.push_back(std::hypot(d.x, d.z));
    }
  }
  out.speed = v;
  out.stride = MedianOf(strides);
  out.cadence = spec.cadence;
  out.turn_rate = w;
  out.travel_direction = alpha;
  out.leg_length = (kThigh + kShank) * scale;
  return out;
}

SyntheticGait MakeStanding(double seconds, double fps) {
  SyntheticGait out;
  out.skeleton = SyntheticHumanoid();
  const int frames = static_cast<int>(std::lround(seconds * fps)) + 1;
  out.clip = EmptyClip("synthetic-stand", frames, fps);
  const glm::dvec3 ankles[2] = {{0.1, kAnkleHeight, 0.0}, {-0.1, kAnkleHeight, 0.0}};
  const double headings[2] = {0.0, 0.0};
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    // Weight shifts from foot to foot every two seconds, and a little breathing.
    const glm::dvec3 pelvis(0.04 * std::sin(kPi * t / 2.0), 0.92 + 0.005 * std::sin(2.0 * t),
                            0.01 * std::sin(0.7 * t));
    WriteFrame(out.clip, f, pelvis, 0.05 * std::sin(0.5 * t), ankles, headings, 1.0);
  }
  out.leg_length = kThigh + kShank;
  return out;
}

SyntheticGait MakeJumps(int jumps, double flight, double rise, double fps) {
  SyntheticGait out;
  out.skeleton = SyntheticHumanoid();
  const double stand = 0.6;  // seconds on the ground between jumps
  const double seconds = stand + jumps * (flight + stand);
  const int frames = static_cast<int>(std::lround(seconds * fps)) + 1;
  out.clip = EmptyClip("synthetic-jumps", frames, fps);
  const double headings[2] = {0.0, 0.0};
  const double gravity = 8.0 * rise / (flight * flight);  // a parabola rising `rise`
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    const double cycle = flight + stand;
    const double local = std::fmod(std::max(0.0, t - stand), cycle);
    const bool airborne = t >= stand && local < flight && t < stand + jumps * cycle;
    const double up = airborne ? 0.5 * gravity * local * (flight - local) : 0.0;
    const glm::dvec3 pelvis(0.0, 0.92 + up, 0.0);
    const glm::dvec3 ankles[2] = {{0.1, kAnkleHeight + up, 0.0}, {-0.1, kAnkleHeight + up, 0.0}};
    WriteFrame(out.clip, f, pelvis, 0.0, ankles, headings, 1.0);
  }
  out.leg_length = kThigh + kShank;
  return out;
}

}  // namespace motionkb::testing
