#include "bench/bench_authoring.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "base/json_text.h"
#include "base/statistics.h"
#include "bench/bench_gltf.h"
#include "motion/keyframe_clip.h"

namespace motionkb {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The baseline: the same frames by slerp (rotations) and lerp (root) between the two keys
// around each frame time, as a runtime without splines would sample the keys.
void BakeBySlerp(const KeyframeClip& keys, Clip& clip) {
  const int frames = keys.frame_count();
  const int joints = static_cast<int>(keys.rotation_keys.size());
  clip.root_positions.resize(frames);
  clip.rotations.resize(static_cast<size_t>(frames) * joints);
  auto bracket = [](const auto& track, double t) {
    size_t i = 0;
    while (i + 2 < track.size() && track[i + 1].time <= t) ++i;
    const double span = track[i + 1].time - track[i].time;
    return std::pair<size_t, float>(
        i, static_cast<float>(std::clamp((t - track[i].time) / span, 0.0, 1.0)));
  };
  for (int f = 0; f < frames; ++f) {
    const double t = f / keys.fps;
    const auto [r, u] = bracket(keys.root_keys, t);
    clip.root_positions[f] =
        glm::mix(keys.root_keys[r].position, keys.root_keys[r + 1].position, u);
    for (int j = 0; j < joints; ++j) {
      const auto& track = keys.rotation_keys[j];
      const auto [i, w] = bracket(track, t);
      clip.rotations[static_cast<size_t>(f) * joints + j] =
          glm::slerp(track[i].rotation, track[i + 1].rotation, w);
    }
  }
}

}  // namespace

int RunBakeBenchmark(const BenchBakeArgs& args) {
  if (!(args.seconds > 0.0) || args.keys < 2 || args.repeat < 1) {
    std::fprintf(stderr, "motionkb: bench bake needs --seconds > 0, --keys >= 2, --repeat >= 1\n");
    return 2;
  }
  const ImportedMotion motion = MakeBenchmarkClip(2);
  const Skeleton& skeleton = motion.skeleton;
  KeyframeClip keys;
  keys.name = "benchmark_keys";
  keys.fps = 30.0;
  keys.duration = args.seconds;
  keys.rotation_keys.resize(skeleton.joint_count());
  for (int i = 0; i < args.keys; ++i) {
    const double t = args.seconds * i / (args.keys - 1);
    const float ft = static_cast<float>(t);
    keys.root_keys.push_back({t, {0.05f * std::sin(2.0f * ft), 0.95f, 1.2f * ft}});
    for (int j = 0; j < skeleton.joint_count(); ++j) {
      const float phase = 0.7f * static_cast<float>(j);
      const glm::vec3 angles(0.4f * std::sin(2.0f * ft + phase), 0.2f * std::sin(1.3f * ft + phase),
                             0.3f * std::cos(2.0f * ft + 0.5f * phase));
      keys.rotation_keys[j].push_back({t, QuatFromEuler(EulerOrder::kZXY, angles)});
    }
  }
  std::vector<double> bake_ms, slerp_ms;
  Clip baseline;
  int frames = 0;
  for (int run = 0; run < args.repeat; ++run) {
    auto start = Clock::now();
    auto clip = BakeKeyframeClip(keys, skeleton);
    bake_ms.push_back(MillisecondsSince(start));
    if (!clip.ok()) {
      std::fprintf(stderr, "motionkb: %s\n", clip.status().message().c_str());
      return 1;
    }
    frames = clip->frame_count();
    start = Clock::now();
    BakeBySlerp(keys, baseline);
    slerp_ms.push_back(MillisecondsSince(start));
  }
  nlohmann::json out = {
      {"benchmark", "bake"},
      {"input",
       {{"skeleton", "benchmark humanoid (bench/bench_gltf.h)"},
        {"joints", skeleton.joint_count()},
        {"seconds", args.seconds},
        {"fps", keys.fps},
        {"frames", frames},
        {"keys_per_track", args.keys}}},
      {"repeat", args.repeat},
      {"bake_ms_median", Median(bake_ms)},
      {"baseline_slerp_ms_median", Median(slerp_ms)},
      {"bake_us_per_frame", 1000.0 * Median(bake_ms) / std::max(frames, 1)},
  };
  std::cout << JsonText(out, 2) << "\n";
  return 0;
}

}  // namespace motionkb
