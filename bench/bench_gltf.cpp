#include "bench/bench_gltf.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "base/json_text.h"
#include "base/statistics.h"
#include "exporters/gltf_writer.h"
#include "exporters/mannequin.h"
#include "importers/gltf_reader.h"

namespace motionkb {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

ImportedMotion MakeBenchmarkClip(int frames) {
  struct Spec {
    const char* name;
    const char* parent;
    glm::vec3 offset;
  };
  static const Spec kJoints[] = {
      {"Hips", nullptr, {0.0f, 0.95f, 0.0f}},
      {"Spine", "Hips", {0.0f, 0.1f, 0.0f}},
      {"Spine1", "Spine", {0.0f, 0.12f, 0.0f}},
      {"Spine2", "Spine1", {0.0f, 0.12f, 0.0f}},
      {"Neck", "Spine2", {0.0f, 0.14f, 0.0f}},
      {"Head", "Neck", {0.0f, 0.1f, 0.02f}},
      {"LeftShoulder", "Spine2", {0.05f, 0.1f, 0.0f}},
      {"LeftArm", "LeftShoulder", {0.13f, 0.0f, 0.0f}},
      {"LeftForeArm", "LeftArm", {0.27f, 0.0f, 0.0f}},
      {"LeftHand", "LeftForeArm", {0.25f, 0.0f, 0.0f}},
      {"LeftFingers", "LeftHand", {0.08f, 0.0f, 0.0f}},
      {"RightShoulder", "Spine2", {-0.05f, 0.1f, 0.0f}},
      {"RightArm", "RightShoulder", {-0.13f, 0.0f, 0.0f}},
      {"RightForeArm", "RightArm", {-0.27f, 0.0f, 0.0f}},
      {"RightHand", "RightForeArm", {-0.25f, 0.0f, 0.0f}},
      {"RightFingers", "RightHand", {-0.08f, 0.0f, 0.0f}},
      {"LeftUpLeg", "Hips", {0.09f, -0.05f, 0.0f}},
      {"LeftLeg", "LeftUpLeg", {0.0f, -0.42f, 0.0f}},
      {"LeftFoot", "LeftLeg", {0.0f, -0.4f, 0.0f}},
      {"LeftToe", "LeftFoot", {0.0f, -0.05f, 0.12f}},
      {"RightUpLeg", "Hips", {-0.09f, -0.05f, 0.0f}},
      {"RightLeg", "RightUpLeg", {0.0f, -0.42f, 0.0f}},
      {"RightFoot", "RightLeg", {0.0f, -0.4f, 0.0f}},
      {"RightToe", "RightFoot", {0.0f, -0.05f, 0.12f}},
  };
  ImportedMotion motion;
  Skeleton& skeleton = motion.skeleton;
  skeleton.name = "benchmark humanoid";
  for (const Spec& spec : kJoints) {
    Joint joint;
    joint.name = spec.name;
    joint.parent = spec.parent == nullptr ? -1 : skeleton.FindJoint(spec.parent);
    joint.offset = spec.offset;
    skeleton.joints.push_back(joint);
  }
  for (const char* leaf : {"Head", "LeftFingers", "RightFingers", "LeftToe", "RightToe"}) {
    const int j = skeleton.FindJoint(leaf);
    skeleton.end_sites.push_back({j, 0.6f * skeleton.joints[j].offset + glm::vec3(0, 0.001f, 0)});
  }
  Clip& clip = motion.clip;
  clip.name = "benchmark_walk";
  clip.fps = 30.0;
  clip.joint_count = skeleton.joint_count();
  const int joints = clip.joint_count;
  for (int f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f / clip.fps);
    clip.root_positions.emplace_back(0.05f * std::sin(2.0f * t), 0.95f + 0.02f * std::sin(4.0f * t),
                                     1.2f * t);
    for (int j = 0; j < joints; ++j) {
      const float phase = 0.7f * static_cast<float>(j);
      const glm::vec3 angles(0.4f * std::sin(2.0f * t + phase), 0.2f * std::sin(1.3f * t + phase),
                             0.3f * std::cos(2.0f * t + 0.5f * phase));
      clip.rotations.push_back(QuatFromEuler(EulerOrder::kZXY, angles));
    }
  }
  return motion;
}

int RunGltfBenchmark(const BenchGltfArgs& args) {
  const ImportedMotion motion = MakeBenchmarkClip(args.frames);
  const Clip* clips[] = {&motion.clip};
  std::string glb;
  std::vector<double> export_ms, import_ms, mannequin_ms;
  size_t vertices = 0;
  for (int run = 0; run < args.repeat; ++run) {
    const auto start = Clock::now();
    auto body = BuildMannequin(motion.skeleton, clips);
    if (!body.ok()) {
      std::fprintf(stderr, "motionkb: %s\n", body.status().message().c_str());
      return 1;
    }
    mannequin_ms.push_back(MillisecondsSince(start));
    GltfCharacter character{"", &motion.skeleton, {&motion.clip}, &*body, {}};
    Status written = WriteGltf({&character, 1}, {}, glb);
    export_ms.push_back(MillisecondsSince(start));
    if (!written.ok()) {
      std::fprintf(stderr, "motionkb: %s\n", written.message().c_str());
      return 1;
    }
    vertices = body->vertex_count();
  }
  int imported_frames = 0;
  for (int run = 0; run < args.repeat; ++run) {
    const auto start = Clock::now();
    auto imported = ParseGltf(glb, "benchmark_walk.glb", "");
    import_ms.push_back(MillisecondsSince(start));
    if (!imported.ok()) {
      std::fprintf(stderr, "motionkb: %s\n", imported.status().message().c_str());
      return 1;
    }
    imported_frames = imported->clips.front().frame_count();
  }
  nlohmann::json out = {{"benchmark", "gltf"},
                        {"input",
                         {{"clip", "synthetic walk (bench/bench_gltf.cpp MakeBenchmarkClip)"},
                          {"frames", args.frames},
                          {"joints", motion.skeleton.joint_count()},
                          {"fps", motion.clip.fps},
                          {"animates", "rotation of every joint, root translation"},
                          {"mannequin_vertices", vertices},
                          {"glb_bytes", glb.size()}}},
                        {"runs", args.repeat},
                        {"statistic", "median"},
                        {"export_glb_with_mannequin_ms", Median(export_ms)},
                        {"of_which_mannequin_ms", Median(mannequin_ms)},
                        {"import_glb_ms", Median(import_ms)},
                        {"imported_frames", imported_frames},
                        {"targets_ms", {{"export", 5.0}, {"import", 5.0}}}};
  std::cout << JsonText(out, 2) << '\n';
  return 0;
}

}  // namespace motionkb
