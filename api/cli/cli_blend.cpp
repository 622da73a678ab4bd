#include "api/cli/cli_blend.h"

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "api/cli/cli_support.h"
#include "app/clip_output.h"
#include "app/make_transition.h"
#include "app/measure_quality.h"
#include "app/retime_clip.h"
#include "app/sample_clip.h"
#include "app/setting_spelling.h"
#include "base/angles.h"
#include "db/library.h"
#include "motion/joint_limits.h"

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
};

namespace {

using nlohmann::json;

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
        Degrees(c.max_step_rad),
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

// The lines every made clip ends with: where it was written and saved.
void PrintWritten(const ClipOutput& output, int64_t saved) {
  if (!output.path.empty()) std::printf("wrote %s\n", output.path.c_str());
  if (saved != 0) {
    std::printf("saved as %s (#%lld)\n", output.save_as.c_str(), static_cast<long long>(saved));
  }
}

// The members a made clip's JSON gains on the command line: output (the file written, or
// null) and, when saved, clip_id (as the service answers a save).
void AddWritten(const ClipOutput& output, int64_t saved, json& out) {
  out["output"] = output.path.empty() ? json(nullptr) : json(output.path);
  if (saved != 0) out["clip_id"] = saved;
}

// ------------------------------------------------------------------ sample

int CmdSample(const std::string& library_path, bool as_json, const BlendCommands& a) {
  SampleRequest request;
  request.clip = a.sample_clip;
  request.time = a.time;
  request.wrap = a.loop ? TimeWrap::kLoop : TimeWrap::kClamp;
  request.euler_order = a.euler_order;
  if (auto order = request.Validate(FlagSpelling); !order.ok()) return Fail(order.status());
  auto library = OpenExisting(library_path, true);
  if (!library.ok()) return Fail(library.status());
  auto sampled = SampleStoredClip(**library, request, FlagSpelling);
  if (!sampled.ok()) return Fail(sampled.status());
  const SampleOutcome& o = *sampled;
  if (as_json) {
    PrintJson(SampleJson(o));
    return 0;
  }
  const Clip& clip = o.stored.clip;
  std::printf("%s at %.4f s (frame %.3f of %d, %s); root at %.4f %.4f %.4f m\n", clip.name.c_str(),
              o.time, o.time * clip.fps, clip.frame_count(), a.loop ? "loop" : "clamp",
              o.pose.root.x, o.pose.root.y, o.pose.root.z);
  std::printf("%-20s %-40s %-26s %s\n", "JOINT", "ROTATION x y z w",
              ("EULER " + std::string(EulerOrderName(o.order)) + " deg").c_str(), "WORLD m");
  constexpr auto kDegreesPerRadian = static_cast<float>(Degrees(1.0));
  for (size_t j = 0; j < o.pose.rotations.size(); ++j) {
    const glm::quat& q = o.pose.rotations[j];
    const glm::vec3 e = EulerFromQuat(o.order, q) * kDegreesPerRadian;
    const glm::vec3& p = o.pose.world[j].position;
    std::printf("%-20s %9.6f %9.6f %9.6f %9.6f  %8.3f %8.3f %8.3f  %8.4f %8.4f %8.4f\n",
                o.stored.skeleton.joints[j].name.c_str(), q.x, q.y, q.z, q.w, e.x, e.y, e.z, p.x,
                p.y, p.z);
  }
  return 0;
}

// ------------------------------------------------------------------ transition

int CmdTransition(const std::string& library_path, bool as_json, const BlendCommands& a) {
  TransitionRequest request;
  Status parsed = ParseClipAtFrame("from", a.from, &request.from_clip, &request.from_frame);
  if (parsed.ok()) parsed = ParseClipAtFrame("to", a.to, &request.to_clip, &request.to_frame);
  if (!parsed.ok()) return Fail(parsed);
  TransitionSettings& settings = request.settings;
  settings.method = a.method;
  settings.duration = a.duration;
  settings.half_life = a.half_life;
  settings.phase_align = !a.no_phase_align;
  settings.head_frames = a.head_frames;
  settings.tail_frames = a.tail_frames;
  // The settings before the output and the library, so that their errors come first.
  if (auto options = settings.Validate(FlagSpelling); !options.ok()) return Fail(options.status());
  Status valid = ValidateClipOutput(a.output);
  if (!valid.ok()) return Fail(valid);
  auto library = OpenExisting(library_path, a.output.save_as.empty());
  if (!library.ok()) return Fail(library.status());
  auto made = MakeTransition(**library, request, FlagSpelling);
  if (!made.ok()) return Fail(made.status());
  const TransitionOutcome& o = *made;
  const int frames = o.clip.frame_count();
  auto saved = WriteClipOutput(**library, o.from.skeleton, o.clip, a.output);
  if (!saved.ok()) return Fail(saved.status());
  if (as_json) {
    json out = TransitionJson(o);
    AddWritten(a.output, *saved, out);
    PrintJson(out);
    return 0;
  }
  const TransitionInfo& info = o.info;
  std::printf(
      "%s -> %s by %s over %.3f s%s: %d frames, A alone to frame %d, B turned %.2f deg "
      "and moved %.3f, %.3f m\n",
      a.from.c_str(), a.to.c_str(), TransitionMethodName(o.options.method), o.options.duration,
      info.phase_aligned ? " (phase-aligned)" : "", frames, info.switch_frame,
      Degrees(info.heading_change), info.offset_x, info.offset_z);
  PrintQuality(o.from.skeleton, o.quality);
  PrintWritten(a.output, *saved);
  return 0;
}

// ------------------------------------------------------------------ retime

int CmdRetime(const std::string& library_path, bool as_json, const BlendCommands& a) {
  const RetimeRequest request{.clip = a.retime_clip, .duration = a.retime_duration};
  if (Status s = request.Validate(FlagSpelling); !s.ok()) return Fail(s);
  Status valid = ValidateClipOutput(a.retime_output);
  if (!valid.ok()) return Fail(valid);
  auto library = OpenExisting(library_path, a.retime_output.save_as.empty());
  if (!library.ok()) return Fail(library.status());
  auto retimed = RetimeStoredClip(**library, request, FlagSpelling);
  if (!retimed.ok()) return Fail(retimed.status());
  const RetimeOutcome& o = *retimed;
  auto saved = WriteClipOutput(**library, o.source.skeleton, o.clip, a.retime_output);
  if (!saved.ok()) return Fail(saved.status());
  if (as_json) {
    json out = RetimeJson(o);
    AddWritten(a.retime_output, *saved, out);
    PrintJson(out);
    return 0;
  }
  std::printf("%s: %.3f s -> %.3f s, %d frames\n", o.source.info.name.c_str(),
              o.source.clip.duration_seconds(), o.duration, o.clip.frame_count());
  PrintQuality(o.source.skeleton, o.quality);
  PrintWritten(a.retime_output, *saved);
  return 0;
}

// ------------------------------------------------------------------ quality

int CmdQuality(const std::string& library_path, bool as_json,
               const std::vector<std::string>& names) {
  auto library = OpenExisting(library_path, true);
  if (!library.ok()) return Fail(library.status());
  auto measured = MeasureQuality(**library, QualityRequest{.clips = names});
  if (!measured.ok()) return Fail(measured.status());
  if (as_json) {
    PrintJson(QualityJson(*measured));
    return 0;
  }
  for (const ClipQuality& m : *measured) {
    std::printf("%s (%d frames)\n", m.stored.clip.name.c_str(), m.stored.clip.frame_count());
    PrintQuality(m.stored.skeleton, m.quality);
  }
  return 0;
}

}  // namespace

std::shared_ptr<BlendCommands> AddBlendCommands(CLI::App& app, const std::string& library,
                                                bool& json, std::function<int()>& run) {
  auto args = std::make_shared<BlendCommands>();
  BlendCommands& a = *args;

  auto* sample = app.add_subcommand(
      "sample", "the pose of a clip at a time: local rotations, Euler angles, world positions");
  sample->add_option("clip", a.sample_clip, "clip name or #id")->required();
  sample->add_option("--time", a.time, "seconds from the clip's first frame")->required();
  sample->add_flag("--loop", a.loop, "wrap the time around the clip (default: clamp to its ends)");
  sample->add_option("--euler-order", a.euler_order, "order of the printed Euler angles (ZXY)");
  AddJsonFlag(*sample, json);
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
  AddJsonFlag(*transition, json);
  transition->callback(
      [&run, &library, &json, &a] { run = [&] { return CmdTransition(library, json, a); }; });

  auto* retime = app.add_subcommand(
      "retime", "a clip played slower or faster along the same path, through the B-splines");
  retime->add_option("clip", a.retime_clip, "clip name or #id")->required();
  retime->add_option("--duration", a.retime_duration, "seconds the result lasts")->required();
  AddClipOutputOptions(*retime, a.retime_output);
  AddJsonFlag(*retime, json);
  retime->callback(
      [&run, &library, &json, &a] { run = [&] { return CmdRetime(library, json, a); }; });

  auto* quality = app.add_subcommand(
      "quality", "foot skate, continuity and joint limits of clips (docs/blending.md)");
  quality->add_option("clips", a.quality_clips, "clip names or #ids")->required();
  AddJsonFlag(*quality, json);
  quality->callback([&run, &library, &json, &a] {
    run = [&] { return CmdQuality(library, json, a.quality_clips); };
  });

  return args;
}

}  // namespace motionkb
