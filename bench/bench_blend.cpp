#include "bench/bench_blend.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "base/angles.h"
#include "base/json_text.h"
#include "importers/bvh_reader.h"
#include "motion/clip.h"
#include "motion/forward_kinematics.h"
#include "motion/skeleton.h"
#include "query/motion_quality.h"
#include "query/pose.h"
#include "query/transition.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

// What the pose figures measure on: the Bandai walk (dataset-1_walk_normal_001.bvh) when the
// folder holds it, else a synthetic 24-joint walking clip.
struct BlendBenchInput {
  std::string name;  // the file or "synthetic 24-joint walk"
  Skeleton skeleton;
  Clip clip;
};

// Nanoseconds per call of `op`: `batch` calls per batch, `repeat` batches, the median batch.
double MedianNsPerOp(const std::function<void()>& op, int batch, int repeat) {
  std::vector<double> ns;
  ns.reserve(static_cast<size_t>(repeat));
  for (int i = 0; i < batch; ++i) op();  // warm up
  for (int r = 0; r < repeat; ++r) {
    const auto start = Clock::now();
    for (int i = 0; i < batch; ++i) op();
    ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - start).count() / batch);
  }
  std::sort(ns.begin(), ns.end());
  return ns[ns.size() / 2];
}

// Keeps a value alive so that the compiler cannot drop the work that made it.
template <class T>
void Keep(const T& value) {
  asm volatile("" : : "r"(&value) : "memory");
}

// A 24-joint humanoid walking in place with sinusoidal joint rotations, 30 fps.
BlendBenchInput SyntheticInput() {
  BlendBenchInput input;
  input.name = "synthetic 24-joint walk";
  Skeleton& s = input.skeleton;
  s.name = "synthetic 24";
  auto add = [&](const char* name, int parent, glm::vec3 offset) {
    s.joints.push_back({name, parent, offset, std::nullopt});
    return s.joint_count() - 1;
  };
  const int hips = add("Hips", -1, {0, 0, 0});
  const int spine = add("Spine", hips, {0, 0.1f, 0});
  const int spine1 = add("Spine1", spine, {0, 0.1f, 0});
  const int chest = add("Chest", spine1, {0, 0.12f, 0});
  const int neck = add("Neck", chest, {0, 0.15f, 0});
  add("Head", neck, {0, 0.1f, 0});
  for (int side = 0; side < 2; ++side) {
    const float x = side == 0 ? 1.0f : -1.0f;
    const char* const arm[] = {"LeftShoulder",  "LeftArm",       "LeftForeArm", "LeftHand",
                               "LeftHandIndex", "RightShoulder", "RightArm",    "RightForeArm",
                               "RightHand",     "RightHandIndex"};
    int parent = chest;
    parent = add(arm[side * 5 + 0], parent, {x * 0.05f, 0.1f, 0});
    parent = add(arm[side * 5 + 1], parent, {x * 0.12f, 0, 0});
    parent = add(arm[side * 5 + 2], parent, {x * 0.28f, 0, 0});
    parent = add(arm[side * 5 + 3], parent, {x * 0.25f, 0, 0});
    add(arm[side * 5 + 4], parent, {x * 0.08f, 0, 0});
  }
  for (int side = 0; side < 2; ++side) {
    const float x = side == 0 ? 1.0f : -1.0f;
    const char* const leg[] = {"LeftUpLeg",  "LeftLeg",  "LeftFoot",  "LeftToeBase",
                               "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"};
    int parent = hips;
    parent = add(leg[side * 4 + 0], parent, {x * 0.09f, -0.05f, 0});
    parent = add(leg[side * 4 + 1], parent, {0, -0.42f, 0});
    parent = add(leg[side * 4 + 2], parent, {0, -0.42f, 0});
    add(leg[side * 4 + 3], parent, {0, -0.06f, 0.12f});
  }
  Clip& c = input.clip;
  c.name = "synthetic";
  c.joint_count = s.joint_count();
  c.fps = 30.0;
  for (int f = 0; f < 120; ++f) {
    const float t = static_cast<float>(f / c.fps);
    c.root_positions.emplace_back(0.0f, 0.9f + 0.02f * std::sin(12.0f * t), 1.3f * t);
    for (int j = 0; j < c.joint_count; ++j) {
      const float phase = 6.0f * t + 0.7f * static_cast<float>(j);
      c.rotations.push_back(glm::normalize(
          glm::angleAxis(0.4f * std::sin(phase), glm::vec3(1, 0, 0)) *
          glm::angleAxis(0.2f * std::cos(phase), glm::normalize(glm::vec3(0, 1, 1)))));
    }
  }
  return input;
}

// The Bandai walk, when the folder holds it.
bool LoadBandai(const fs::path& dir, const char* stem, BlendBenchInput* input) {
  const fs::path file = dir / (std::string(stem) + ".bvh");
  std::error_code ec;
  if (!fs::exists(file, ec)) return false;
  BvhReader reader;
  auto motion = reader.ReadFile(file.string());
  if (!motion.ok()) return false;
  input->name = file.filename().string();
  input->skeleton = std::move(motion->skeleton);
  input->clip = std::move(motion->clip);
  return true;
}

fs::path BandaiDir(const BenchBlendArgs& args) {
  if (!args.dir.empty()) return args.dir;
  const char* mocap = std::getenv("MOTIONKB_MOCAP_DIR");
  if (mocap != nullptr && *mocap != '\0') return fs::path(mocap) / "bandai-namco-1";
  return {};
}

// Reference sampling with glm::slerp (acos and sin per joint): the competitor.
void GlmSample(const Clip& clip, double t, glm::vec3* root, glm::quat* rotations) {
  const double f = std::clamp(t * clip.fps, 0.0, static_cast<double>(clip.frame_count() - 1));
  const int i0 = std::min(static_cast<int>(f), clip.frame_count() - 2);
  const float alpha = static_cast<float>(f - i0);
  const int joints = clip.joint_count;
  const glm::quat* r0 = clip.rotations.data() + static_cast<size_t>(i0) * joints;
  const glm::quat* r1 = r0 + joints;
  *root = glm::mix(clip.root_positions[i0], clip.root_positions[i0 + 1], alpha);
  for (int j = 0; j < joints; ++j) {
    const glm::quat b = glm::dot(r0[j], r1[j]) < 0.0f ? -r1[j] : r1[j];
    rotations[j] = glm::slerp(r0[j], b, alpha);
  }
}

struct Pose {
  glm::vec3 root{0.0f};
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  explicit Pose(int joints) : rotations(joints), translations(joints) {}
  PoseSpan Span() { return {&root, rotations, translations}; }
  PoseView View() const { return {root, rotations, translations}; }
};

json MeasurePoses(const BlendBenchInput& input, int repeat) {
  const Skeleton& skeleton = input.skeleton;
  const Clip& clip = input.clip;
  const int joints = clip.joint_count;
  constexpr int kBatch = 2000;
  // Times between frames, spread over the clip (not frame times: those are copies).
  std::vector<double> times(64);
  for (size_t k = 0; k < times.size(); ++k) {
    times[k] = std::fmod(0.4173 + 0.737 * static_cast<double>(k), clip.duration_seconds());
  }
  size_t next = 0;
  auto time = [&] { return times[next++ & 63]; };
  Pose pose(joints);
  std::vector<Pose> poses(4, Pose(joints));
  std::vector<int> parents;
  for (const Joint& joint : skeleton.joints) parents.push_back(joint.parent);
  std::vector<JointTransform> world(joints);
  const std::vector<float> weights = {0.4f, 0.3f, 0.2f, 0.1f};
  std::vector<PoseView> views;
  for (int k = 0; k < 4; ++k) {
    (void)SamplePose(clip, skeleton, time(), TimeWrap::kLoop, poses[k].Span());
    views.push_back(poses[k].View());
  }

  json out;
  out["joints"] = joints;
  out["batch"] = kBatch;
  out["batches"] = repeat;
  // Baseline: copying one frame's local pose (rotations and translations).
  const size_t frame_bytes = sizeof(glm::quat) * joints;
  size_t copy_frame = 0;
  out["baseline_memcpy_pose_ns"] = MedianNsPerOp(
      [&] {
        const size_t f = (copy_frame++ * 7) % static_cast<size_t>(clip.frame_count());
        std::memcpy(pose.rotations.data(), clip.rotations.data() + f * joints, frame_bytes);
        pose.root = clip.root_positions[f];
        Keep(pose.rotations[0]);
      },
      kBatch, repeat);
  out["baseline_glm_slerp_sample_ns"] = MedianNsPerOp(
      [&] {
        GlmSample(clip, time(), &pose.root, pose.rotations.data());
        Keep(pose.rotations[joints - 1]);
      },
      kBatch, repeat);
  out["sample_ns"] = MedianNsPerOp(
      [&] {
        (void)SamplePose(clip, skeleton, time(), TimeWrap::kLoop, pose.Span());
        Keep(pose.rotations[joints - 1]);
      },
      kBatch, repeat);
  out["sample_rotations_only_ns"] = MedianNsPerOp(
      [&] {
        (void)SamplePose(clip, skeleton, time(), TimeWrap::kLoop, {&pose.root, pose.rotations, {}});
        Keep(pose.rotations[joints - 1]);
      },
      kBatch, repeat);
  out["blend4_ns"] = MedianNsPerOp(
      [&] {
        (void)BlendPoses(views, weights, {}, pose.Span());
        Keep(pose.rotations[joints - 1]);
      },
      kBatch, repeat);
  std::vector<float> mask(4 * static_cast<size_t>(joints), 1.0f);
  for (int j = 0; j < joints; j += 2) mask[j] = 0.0f;
  out["blend4_masked_ns"] = MedianNsPerOp(
      [&] {
        (void)BlendPoses(views, weights, mask, pose.Span());
        Keep(pose.rotations[joints - 1]);
      },
      kBatch, repeat);
  out["fk_ns"] = MedianNsPerOp(
      [&] {
        LocalToWorld(parents, pose.rotations, pose.translations, world);
        Keep(world[joints - 1]);
      },
      kBatch, repeat);
  out["sample_blend_fk_ns"] = MedianNsPerOp(
      [&] {
        (void)SamplePose(clip, skeleton, time(), TimeWrap::kLoop, poses[0].Span());
        (void)BlendPoses(views, weights, {}, pose.Span());
        LocalToWorld(parents, pose.rotations, pose.translations, world);
        Keep(world[joints - 1]);
      },
      kBatch, repeat);
  out["sample4_blend4_fk_ns"] = MedianNsPerOp(
      [&] {
        for (int k = 0; k < 4; ++k) {
          (void)SamplePose(clip, skeleton, time(), TimeWrap::kLoop, poses[k].Span());
        }
        (void)BlendPoses(views, weights, {}, pose.Span());
        LocalToWorld(parents, pose.rotations, pose.translations, world);
        Keep(world[joints - 1]);
      },
      kBatch / 4, repeat);
  out["note"] =
      "sample_blend_fk: one pose sampled, four blended, world transforms of all joints; "
      "sample4_blend4_fk samples all four sources";
  return out;
}

// Skate and continuity of Bandai transitions at the first left step onset after 1.5 s in A
// and after 1.0 s in B, both methods, 0.4 s.
json TransitionQuality(const fs::path& dir) {
  json rows = json::array();
  const std::pair<const char*, const char*> pairs[] = {
      {"dataset-1_walk_normal_001", "dataset-1_run_happy_001"},
      {"dataset-1_walk_normal_001", "dataset-1_walk_happy_001"},
      {"dataset-1_run_happy_001", "dataset-1_walk_normal_001"},
  };
  for (const auto& [name_a, name_b] : pairs) {
    BlendBenchInput a, b;
    if (!LoadBandai(dir, name_a, &a) || !LoadBandai(dir, name_b, &b)) continue;
    const SkeletonFeet feet = DetectFeet(a.skeleton);
    ClipAnalysis analysis_a, analysis_b;
    if (!AnalyzeClip(a.skeleton, a.clip, feet, {}, &analysis_a).ok() ||
        !AnalyzeClip(a.skeleton, b.clip, feet, {}, &analysis_b).ok()) {
      continue;
    }
    auto onset = [](const ClipAnalysis& analysis, double seconds) {
      for (const FootContact& c : analysis.contacts) {
        if (c.foot == Side::kLeft && c.step && c.first >= seconds * analysis.fps) return c.first;
      }
      return -1;
    };
    const int i = onset(analysis_a, 1.5), j = onset(analysis_b, 1.0);
    if (i < 0 || j < 0) continue;
    auto qa = MeasureMotionQuality(a.skeleton, a.clip);
    auto qb = MeasureMotionQuality(a.skeleton, b.clip);
    if (!qa.ok() || !qb.ok()) continue;
    for (TransitionMethod method : {TransitionMethod::kCrossfade, TransitionMethod::kInertialize}) {
      TransitionOptions options;
      options.method = method;
      TransitionInfo info;
      const auto start = Clock::now();
      auto out = Transition(a.clip, i, b.clip, j, a.skeleton, options, &info);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      if (!out.ok()) continue;
      auto q = MeasureMotionQuality(a.skeleton, *out);
      if (!q.ok()) continue;
      rows.push_back({{"a", a.name + "@" + std::to_string(i)},
                      {"b", b.name + "@" + std::to_string(j)},
                      {"method", TransitionMethodName(method)},
                      {"duration_s", options.duration},
                      {"phase_aligned", info.phase_aligned},
                      {"transition_ms", ms},
                      {"frames", out->frame_count()},
                      {"skate_mean_cm", q->skate.mean_cm},
                      {"skate_max_cm", q->skate.max_cm},
                      {"skate_p95_cm", q->skate.p95_cm},
                      {"contacts", q->skate.contacts},
                      {"source_skate_mean_cm", {qa->skate.mean_cm, qb->skate.mean_cm}},
                      {"source_skate_max_cm", {qa->skate.max_cm, qb->skate.max_cm}},
                      {"max_rotation_step_deg", q->continuity.max_step_rad / kDeg},
                      {"source_max_rotation_step_deg",
                       {qa->continuity.max_step_rad / kDeg, qb->continuity.max_step_rad / kDeg}},
                      {"sign_flips", q->continuity.sign_flips}});
    }
  }
  return rows;
}

}  // namespace

int RunBlendBenchmark(const BenchBlendArgs& args) {
  const fs::path dir = BandaiDir(args);
  BlendBenchInput bandai;
  const bool have_bandai = !dir.empty() && LoadBandai(dir, "dataset-1_walk_normal_001", &bandai);
  BlendBenchInput synthetic = SyntheticInput();
  json report;
  report["benchmark"] = "blend";
  report["repeat"] = args.repeat;
  report["unit"] = "ns per op, median of the batches";
  json inputs = json::array();
  for (const BlendBenchInput* input : {have_bandai ? &bandai : nullptr, &synthetic}) {
    if (input == nullptr) continue;
    json section = MeasurePoses(*input, args.repeat);
    section["input"] = input->name;
    section["frames"] = input->clip.frame_count();
    inputs.push_back(std::move(section));
  }
  report["poses"] = std::move(inputs);
  if (have_bandai) {
    report["transition_quality"] = TransitionQuality(dir);
  } else {
    report["transition_quality"] =
        "skipped: no Bandai folder (give --dir or set MOTIONKB_MOCAP_DIR)";
  }
  std::cout << JsonText(report, 2) << '\n';
  return 0;
}

}  // namespace motionkb
