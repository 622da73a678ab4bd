#include "api/cli/cli_blend.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "api/cli/cli_support.h"
#include "app/clip_operations.h"
#include "app/clip_output.h"
#include "base/json_text.h"
#include "bench/bench_blend.h"
#include "db/library.h"
#include "motion/euler.h"
#include "motion/forward_kinematics.h"
#include "query/motion_quality.h"
#include "query/pose.h"
#include "query/retime.h"
#include "query/transition.h"

namespace motionkb {

struct BlendCommands {
  // sample
  std::string sample_clip;
  double time = 0.0;
  bool loop = false;
  std::string euler_order = "ZXY";
  // transition
  std::string from, to;
  double duration = 0.4;
  std::string method = "crossfade";
  double half_life = 0.0;
  bool no_phase_align = false;
  int head_frames = -1, tail_frames = -1;
  ClipOutput output;
  // retime
  std::string retime_clip;
  double retime_duration = 0.0;
  ClipOutput retime_output;
  // quality
  std::vector<std::string> quality_clips;
  // bench blend
  BenchBlendArgs bench;
};

namespace {

using nlohmann::json;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

json Vec(const glm::vec3& v) { return json::array({v.x, v.y, v.z}); }

struct Loaded {
  ClipInfo info;
  Clip clip;
  Skeleton skeleton;
};

Result<Loaded> LoadClip(Library& library, const std::string& name) {
  auto info = library.FindClip(name);
  if (!info.ok()) return info.status();
  auto clip = library.ReadClip(info->id);
  if (!clip.ok()) return clip.status();
  auto skeleton = library.GetSkeleton(info->skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  return Loaded{*info, std::move(clip).value(), std::move(skeleton).value()};
}

// "walk@12" into the clip name and the frame; kInvalidArgument naming `what` otherwise.
Status ParseClipAtFrame(const std::string& what, const std::string& text, std::string* name,
                        int* frame) {
  const size_t at = text.rfind('@');
  if (at == std::string::npos || at == 0 || at + 1 == text.size()) {
    return Status::InvalidArgument(what + " '" + text + "': give CLIP@FRAME, e.g. walk@30");
  }
  *name = text.substr(0, at);
  const char* begin = text.data() + at + 1;
  const char* end = text.data() + text.size();
  const auto [stop, ec] = std::from_chars(begin, end, *frame);
  if (ec != std::errc() || stop != end) {
    return Status::InvalidArgument(what + " '" + text + "': frame '" + text.substr(at + 1) +
                                   "' is not a whole number");
  }
  return Status::Ok();
}

json QualityJson(const Skeleton& skeleton, const MotionQuality& q) {
  return MotionQualityJson(skeleton, q);
}

void PrintQuality(const Skeleton& skeleton, const MotionQuality& q) {
  const ContinuityReport& c = q.continuity;
  if (q.has_feet) {
    std::printf("  foot skate: %d contacts, mean %.2f cm, p95 %.2f cm, max %.2f cm per contact\n",
                q.skate.contacts, q.skate.mean_cm, q.skate.p95_cm, q.skate.max_cm);
  } else {
    std::printf("  foot skate: not measured (%s)\n", q.note.c_str());
  }
  if (!c.finite) {
    std::printf("  continuity: frame %d is not finite\n", c.first_non_finite);
  } else {
    std::printf(
        "  continuity: largest rotation step %.2f deg (%s, frame %d), %d sign flips, "
        "largest root step %.3f m (%s)\n",
        c.max_step_rad * kDegPerRad,
        c.max_step_joint >= 0 ? skeleton.joints[c.max_step_joint].name.c_str() : "-",
        c.max_step_frame, c.sign_flips, c.max_root_step_m,
        skeleton.joints[c.root_step_joint].name.c_str());
  }
  if (c.limits.ok()) {
    std::printf("  joint limits: respected\n");
  } else {
    std::printf("  joint limits: %lld violations, e.g. %s\n",
                static_cast<long long>(c.limits.violations),
                DescribeViolation(skeleton, c.limits.listed.front()).c_str());
  }
}

// ------------------------------------------------------------------ sample

int CmdSample(const std::string& library_path, bool as_json, const BlendCommands& a) {
  if (!std::isfinite(a.time)) return Fail("--time must be a finite number of seconds");
  const auto order = ParseEulerOrder(a.euler_order);
  if (!order) {
    return Fail("--euler-order '" + a.euler_order + "' is not one of XYZ, XZY, YXZ, YZX, ZXY, ZYX");
  }
  auto library = OpenExisting(library_path, true);
  if (!library.ok()) return Fail(library.status());
  auto loaded = LoadClip(**library, a.sample_clip);
  if (!loaded.ok()) return Fail(loaded.status());
  const Clip& clip = loaded->clip;
  const Skeleton& skeleton = loaded->skeleton;
  const int joints = skeleton.joint_count();
  glm::vec3 root(0.0f);
  std::vector<glm::quat> rotations(joints);
  std::vector<glm::vec3> translations(joints);
  const TimeWrap wrap = a.loop ? TimeWrap::kLoop : TimeWrap::kClamp;
  Status sampled = SamplePose(clip, skeleton, a.time, wrap, {&root, rotations, translations});
  if (!sampled.ok()) return Fail(sampled);
  std::vector<int> parents;
  for (const Joint& joint : skeleton.joints) parents.push_back(joint.parent);
  std::vector<JointTransform> world(joints);
  LocalToWorld(parents, rotations, translations, world);

  if (as_json) {
    json rows = json::array();
    for (int j = 0; j < joints; ++j) {
      const glm::quat& q = rotations[j];
      rows.push_back({{"name", skeleton.joints[j].name},
                      {"rotation", {q.x, q.y, q.z, q.w}},
                      {"euler_deg", Vec(EulerFromQuat(*order, q) * static_cast<float>(kDegPerRad))},
                      {"world_position", Vec(world[j].position)}});
    }
    json out = {{"clip", clip.name},
                {"time", a.time},
                {"wrap", a.loop ? "loop" : "clamp"},
                {"fps", clip.fps},
                {"frame_count", clip.frame_count()},
                {"frame", a.time * clip.fps},
                {"root_position", Vec(root)},
                {"euler_order", EulerOrderName(*order)},
                {"joints", std::move(rows)}};
    std::cout << JsonText(out, 2) << '\n';
    return 0;
  }
  std::printf("%s at %.4f s (frame %.3f of %d, %s); root at %.4f %.4f %.4f m\n", clip.name.c_str(),
              a.time, a.time * clip.fps, clip.frame_count(), a.loop ? "loop" : "clamp", root.x,
              root.y, root.z);
  std::printf("%-20s %-40s %-26s %s\n", "JOINT", "ROTATION x y z w",
              ("EULER " + std::string(EulerOrderName(*order)) + " deg").c_str(), "WORLD m");
  for (int j = 0; j < joints; ++j) {
    const glm::quat& q = rotations[j];
    const glm::vec3 e = EulerFromQuat(*order, q) * static_cast<float>(kDegPerRad);
    const glm::vec3& p = world[j].position;
    std::printf("%-20s %9.6f %9.6f %9.6f %9.6f  %8.3f %8.3f %8.3f  %8.4f %8.4f %8.4f\n",
                skeleton.joints[j].name.c_str(), q.x, q.y, q.z, q.w, e.x, e.y, e.z, p.x, p.y, p.z);
  }
  return 0;
}

// ------------------------------------------------------------------ transition

int CmdTransition(const std::string& library_path, bool as_json, const BlendCommands& a) {
  std::string name_a, name_b;
  int frame_a = 0, frame_b = 0;
  Status parsed = ParseClipAtFrame("from", a.from, &name_a, &frame_a);
  if (parsed.ok()) parsed = ParseClipAtFrame("to", a.to, &name_b, &frame_b);
  if (!parsed.ok()) return Fail(parsed);
  TransitionSettings settings;
  settings.method = a.method;
  settings.duration = a.duration;
  settings.half_life = a.half_life;
  settings.phase_align = !a.no_phase_align;
  settings.head_frames = a.head_frames;
  settings.tail_frames = a.tail_frames;
  auto options = MakeTransitionOptions(settings, [](std::string_view setting) {
    std::string flag = "--" + std::string(setting);
    std::replace(flag.begin(), flag.end(), '_', '-');
    return flag;
  });
  if (!options.ok()) return Fail(options.status());
  Status valid = ValidateClipOutput(a.output);
  if (!valid.ok()) return Fail(valid);
  auto library = OpenExisting(library_path, a.output.save_as.empty());
  if (!library.ok()) return Fail(library.status());
  auto la = LoadClip(**library, name_a);
  if (!la.ok()) return Fail(la.status());
  auto lb = LoadClip(**library, name_b);
  if (!lb.ok()) return Fail(lb.status());
  TransitionInfo info;
  auto clip = TransitionAcross(la->clip, frame_a, la->skeleton, lb->clip, frame_b, lb->skeleton,
                               *options, &info);
  if (!clip.ok()) return Fail(clip.status());
  auto quality = MeasureMotionQuality(la->skeleton, *clip);
  if (!quality.ok()) return Fail(quality.status());
  const int frames = clip->frame_count();
  auto saved = WriteClipOutput(**library, la->skeleton, std::move(clip).value(), a.output);
  if (!saved.ok()) return Fail(saved.status());
  if (as_json) {
    json out = {{"from", a.from}, {"to", a.to}};
    out.update(TransitionFactsJson(*options, info, frames));
    out["output"] = a.output.path.empty() ? json(nullptr) : json(a.output.path);
    out["saved_id"] = *saved != 0 ? json(*saved) : json(nullptr);
    out["quality"] = QualityJson(la->skeleton, *quality);
    std::cout << JsonText(out, 2) << '\n';
    return 0;
  }
  std::printf(
      "%s -> %s by %s over %.3f s%s: %d frames, A alone to frame %d, B turned %.2f deg "
      "and moved %.3f, %.3f m\n",
      a.from.c_str(), a.to.c_str(), TransitionMethodName(options->method), a.duration,
      info.phase_aligned ? " (phase-aligned)" : "", frames, info.switch_frame,
      info.heading_change * kDegPerRad, info.offset_x, info.offset_z);
  PrintQuality(la->skeleton, *quality);
  if (!a.output.path.empty()) std::printf("wrote %s\n", a.output.path.c_str());
  if (*saved != 0) {
    std::printf("saved as %s (#%lld)\n", a.output.save_as.c_str(), static_cast<long long>(*saved));
  }
  return 0;
}

// ------------------------------------------------------------------ retime

int CmdRetime(const std::string& library_path, bool as_json, const BlendCommands& a) {
  if (!(a.retime_duration > 0.0) || !std::isfinite(a.retime_duration)) {
    return Fail("--duration must be a positive number of seconds");
  }
  Status valid = ValidateClipOutput(a.retime_output);
  if (!valid.ok()) return Fail(valid);
  auto library = OpenExisting(library_path, a.retime_output.save_as.empty());
  if (!library.ok()) return Fail(library.status());
  auto loaded = LoadClip(**library, a.retime_clip);
  if (!loaded.ok()) return Fail(loaded.status());
  auto clip = RetimeClip(loaded->clip, loaded->skeleton, a.retime_duration);
  if (!clip.ok()) return Fail(a.retime_clip + ": " + clip.status().message());
  auto source_quality = MeasureMotionQuality(loaded->skeleton, loaded->clip);
  if (!source_quality.ok()) return Fail(source_quality.status());
  auto quality = MeasureMotionQuality(loaded->skeleton, *clip);
  if (!quality.ok()) return Fail(quality.status());
  const int frames = clip->frame_count();
  auto saved =
      WriteClipOutput(**library, loaded->skeleton, std::move(clip).value(), a.retime_output);
  if (!saved.ok()) return Fail(saved.status());
  if (as_json) {
    json out = {
        {"clip", loaded->info.name},
        {"source_duration", loaded->clip.duration_seconds()},
        {"duration", a.retime_duration},
        {"frames", frames},
        {"output", a.retime_output.path.empty() ? json(nullptr) : json(a.retime_output.path)},
        {"saved_id", *saved != 0 ? json(*saved) : json(nullptr)},
        {"source_quality", QualityJson(loaded->skeleton, *source_quality)},
        {"quality", QualityJson(loaded->skeleton, *quality)}};
    std::cout << JsonText(out, 2) << '\n';
    return 0;
  }
  std::printf("%s: %.3f s -> %.3f s, %d frames\n", loaded->info.name.c_str(),
              loaded->clip.duration_seconds(), a.retime_duration, frames);
  PrintQuality(loaded->skeleton, *quality);
  if (!a.retime_output.path.empty()) std::printf("wrote %s\n", a.retime_output.path.c_str());
  if (*saved != 0) {
    std::printf("saved as %s (#%lld)\n", a.retime_output.save_as.c_str(),
                static_cast<long long>(*saved));
  }
  return 0;
}

// ------------------------------------------------------------------ quality

int CmdQuality(const std::string& library_path, bool as_json,
               const std::vector<std::string>& names) {
  auto library = OpenExisting(library_path, true);
  if (!library.ok()) return Fail(library.status());
  json rows = json::array();
  for (const std::string& name : names) {
    auto loaded = LoadClip(**library, name);
    if (!loaded.ok()) return Fail(loaded.status());
    auto quality = MeasureMotionQuality(loaded->skeleton, loaded->clip);
    if (!quality.ok()) return Fail(quality.status());
    if (as_json) {
      json row = QualityJson(loaded->skeleton, *quality);
      row["clip"] = loaded->clip.name;
      row["frames"] = loaded->clip.frame_count();
      rows.push_back(std::move(row));
    } else {
      std::printf("%s (%d frames)\n", loaded->clip.name.c_str(), loaded->clip.frame_count());
      PrintQuality(loaded->skeleton, *quality);
    }
  }
  if (as_json) std::cout << JsonText(json{{"clips", std::move(rows)}}, 2) << '\n';
  return 0;
}

}  // namespace

std::shared_ptr<BlendCommands> AddBlendCommands(CLI::App& app, CLI::App& bench,
                                                const std::string& library, bool& json,
                                                std::function<int()>& run) {
  auto args = std::make_shared<BlendCommands>();
  BlendCommands& a = *args;

  auto* sample = app.add_subcommand(
      "sample", "the pose of a clip at a time: local rotations, Euler angles, world positions");
  sample->add_option("clip", a.sample_clip, "clip name or #id")->required();
  sample->add_option("--time", a.time, "seconds from the clip's first frame")->required();
  sample->add_flag("--loop", a.loop, "wrap the time around the clip (default: clamp to its ends)");
  sample->add_option("--euler-order", a.euler_order, "order of the printed Euler angles (ZXY)");
  sample->add_flag("--json", json, "print JSON");
  sample->callback(
      [&run, &library, &json, &a] { run = [&] { return CmdSample(library, json, a); }; });

  auto* transition = app.add_subcommand(
      "transition", "a clip that plays A up to a frame, then blends into B from a frame on");
  transition->add_option("from", a.from, "CLIP_A@FRAME: where A is left")->required();
  transition->add_option("to", a.to, "CLIP_B@FRAME: where B is joined")->required();
  transition->add_option("--duration", a.duration, "seconds of the transition (default 0.4)");
  transition->add_option("--method", a.method, "crossfade (default) or inertialize");
  transition->add_option("--half-life", a.half_life,
                         "inertialize: seconds for a still offset to halve (default duration/4)");
  transition->add_flag("--no-phase-align", a.no_phase_align,
                       "crossfade: play both clips at their own pace (default: in step)");
  transition->add_option("--head-frames", a.head_frames,
                         "frames of A kept before FRAME (default: all)");
  transition->add_option("--tail-frames", a.tail_frames,
                         "frames of B kept after the transition (default: all B has left)");
  AddClipOutputOptions(*transition, a.output);
  transition->add_flag("--json", json, "print JSON");
  transition->callback(
      [&run, &library, &json, &a] { run = [&] { return CmdTransition(library, json, a); }; });

  auto* retime = app.add_subcommand(
      "retime", "a clip played slower or faster along the same path, through the B-splines");
  retime->add_option("clip", a.retime_clip, "clip name or #id")->required();
  retime->add_option("--duration", a.retime_duration, "seconds the result lasts")->required();
  AddClipOutputOptions(*retime, a.retime_output);
  retime->add_flag("--json", json, "print JSON");
  retime->callback(
      [&run, &library, &json, &a] { run = [&] { return CmdRetime(library, json, a); }; });

  auto* quality = app.add_subcommand(
      "quality", "foot skate, continuity and joint limits of clips (docs/blending.md)");
  quality->add_option("clips", a.quality_clips, "clip names or #ids")->required();
  quality->add_flag("--json", json, "print JSON");
  quality->callback([&run, &library, &json, &a] {
    run = [&] { return CmdQuality(library, json, a.quality_clips); };
  });

  auto* bench_blend = bench.add_subcommand(
      "blend", "sampling, 4-pose blending and sample+blend+FK cost (ns/op), transition quality");
  bench_blend->add_option("--repeat", a.bench.repeat, "batches per figure (median; default 31)")
      ->check(CLI::Range(1, 100000));
  bench_blend->add_option("--dir", a.bench.dir,
                          "Bandai BVH folder (default $MOTIONKB_MOCAP_DIR/bandai-namco-1)");
  bench_blend->callback([&run, &a] { run = [&] { return RunBlendBenchmark(a.bench); }; });
  return args;
}

}  // namespace motionkb
