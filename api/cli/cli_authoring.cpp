#include "api/cli/cli_authoring.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>

#include "api/cli/cli_support.h"
#include "app/manage_skeletons.h"
#include "base/angles.h"
#include "importers/json_clip.h"

namespace motionkb {

struct AuthoringCommands {
  std::string limits_target;
  std::vector<std::string> limits_set;
  std::vector<std::string> limits_clear;
  std::string limits_order;
  std::string limits_from;
};

namespace {

std::optional<double> ParseNumber(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

// Degrees for people: whole numbers as such, else one decimal more than needed is not shown.
std::string Degrees(float radians) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", static_cast<double>(radians) * kDegPerRad);
  return text;
}

void PrintLimits(const Skeleton& skeleton) {
  const auto limited = std::count_if(skeleton.joints.begin(), skeleton.joints.end(),
                                     [](const Joint& joint) { return joint.limits.has_value(); });
  std::printf("skeleton #%lld %s: %d joints, %lld with limits (degrees)\n",
              static_cast<long long>(skeleton.id), skeleton.name.c_str(), skeleton.joint_count(),
              static_cast<long long>(limited));
  size_t width = 5;
  for (const Joint& joint : skeleton.joints) width = std::max(width, joint.name.size());
  std::printf("%-*s  %-5s  %s\n", static_cast<int>(width), "JOINT", "ORDER", "RANGES");
  for (const Joint& joint : skeleton.joints) {
    if (!joint.limits) {
      std::printf("%-*s  %-5s  free\n", static_cast<int>(width), joint.name.c_str(), "-");
      continue;
    }
    std::string ranges;
    for (int i = 0; i < 3; ++i) {
      if (i > 0) ranges += "  ";
      ranges += static_cast<char>('x' + EulerAxis(joint.limits->order, i));
      ranges += ' ' + Degrees(joint.limits->min[i]) + ".." + Degrees(joint.limits->max[i]);
    }
    std::printf("%-*s  %-5s  %s\n", static_cast<int>(width), joint.name.c_str(),
                std::string(EulerOrderName(joint.limits->order)).c_str(), ranges.c_str());
  }
}

int CmdLimits(const std::string& library_path, bool as_json, const AuthoringCommands& a) {
  const bool changing = !a.limits_set.empty() || !a.limits_clear.empty() || !a.limits_from.empty();
  if (!a.limits_order.empty() && a.limits_set.empty()) {
    return Fail("--order applies to --set (the order of limits a joint does not have yet)");
  }
  std::optional<EulerOrder> order;
  if (!a.limits_order.empty()) {
    order = ParseEulerOrder(a.limits_order);
    if (!order) {
      return Fail("--order '" + a.limits_order +
                  "': unknown Euler order (use XYZ, XZY, YXZ, YZX, ZXY or ZYX)");
    }
  }
  std::vector<LimitSetting> settings;
  for (const std::string& text : a.limits_set) {
    auto setting = ParseLimitSetting(text);
    if (!setting.ok()) return Fail(setting.status());
    settings.push_back(std::move(setting).value());
  }
  std::optional<Skeleton> document;
  if (!a.limits_from.empty()) {
    auto read = ReadJsonSkeletonFile(a.limits_from);
    if (!read.ok()) return Fail(read.status());
    document = std::move(read).value();
  }

  auto library = OpenExisting(library_path, !changing);
  if (!library.ok()) return Fail(library.status());
  auto id = FindSkeleton(**library, a.limits_target);
  if (!id.ok()) return Fail(id.status());
  auto skeleton = (*library)->GetSkeleton(*id);
  if (!skeleton.ok()) return Fail(skeleton.status());

  if (changing) {
    // The new limits of every joint touched, starting from what is stored; the flags are
    // checked here so that an error names the flag (app/manage_skeletons.h stores them).
    JointLimitChanges changes;
    const std::string label = "skeleton #" + std::to_string(*id);
    if (document) {
      for (const Joint& joint : document->joints) {
        if (skeleton->FindJoint(joint.name) < 0) {
          return Fail(a.limits_from + ": joint '" + joint.name + "' is not in " + label +
                      "; nothing was changed");
        }
        changes[joint.name] = joint.limits;
      }
    }
    for (const std::string& name : a.limits_clear) {
      if (skeleton->FindJoint(name) < 0) {
        return Fail("--clear " + name + ": " + label + " has no joint '" + name + "'");
      }
      changes[name] = std::nullopt;
    }
    for (size_t i = 0; i < settings.size(); ++i) {
      const LimitSetting& setting = settings[i];
      const int joint = skeleton->FindJoint(setting.joint);
      if (joint < 0) {
        return Fail("--set " + a.limits_set[i] + ": " + label + " has no joint '" + setting.joint +
                    "'");
      }
      if (std::find(a.limits_clear.begin(), a.limits_clear.end(), setting.joint) !=
          a.limits_clear.end()) {
        return Fail("joint '" + setting.joint + "' is both --set and --clear");
      }
      auto found = changes.find(setting.joint);
      auto limits = WithAxisRange(found != changes.end()
                                      ? found->second
                                      : skeleton->joints[static_cast<size_t>(joint)].limits,
                                  setting.axis, setting.min, setting.max, order);
      if (!limits.ok()) {
        return Fail("--set " + a.limits_set[i] + ": joint '" + setting.joint + "' " +
                    limits.status().message() + "; --clear it first to change the order");
      }
      changes[setting.joint] = *limits;
    }
    auto after = SetJointLimits(**library, *id, changes);
    if (!after.ok()) return Fail(after.status());
    skeleton = std::move(after->skeleton);
    if (!as_json) {
      std::printf("changed the limits of %zu joint%s\n", changes.size(),
                  changes.size() == 1 ? "" : "s");
    }
  }

  if (as_json) {
    PrintJson(JointLimitsJson(*skeleton));
    return 0;
  }
  PrintLimits(*skeleton);
  return 0;
}

}  // namespace

Result<LimitSetting> ParseLimitSetting(const std::string& text) {
  const auto malformed = [&text](const std::string& why) {
    return Status::InvalidArgument("--set '" + text + "': " + why +
                                   " (expected JOINT:AXIS=MIN..MAX in degrees, e.g. "
                                   "LeftLeg:x=-120..30)");
  };
  const size_t eq = text.find('=');
  if (eq == std::string::npos) return malformed("no '='");
  const std::string left = text.substr(0, eq);
  const size_t colon = left.rfind(':');  // joint names may hold ':' (mixamorig:Hips)
  if (colon == std::string::npos || colon == 0) return malformed("no JOINT:AXIS before '='");
  LimitSetting setting;
  setting.joint = left.substr(0, colon);
  const std::string axis = left.substr(colon + 1);
  if (axis.size() != 1 || std::string_view("xyzXYZ").find(axis[0]) == std::string_view::npos) {
    return malformed("axis '" + axis + "' is not x, y or z");
  }
  setting.axis = std::tolower(static_cast<unsigned char>(axis[0])) - 'x';
  const std::string range = text.substr(eq + 1);
  const size_t dots = range.find("..");
  if (dots == std::string::npos) return malformed("no MIN..MAX range");
  const auto lo = ParseNumber(std::string_view(range).substr(0, dots));
  const auto hi = ParseNumber(std::string_view(range).substr(dots + 2));
  if (!lo || !hi) return malformed("MIN and MAX must be numbers");
  if (*lo > *hi) return malformed("MIN is above MAX");
  if (*lo < -360.0 || *hi > 360.0) return malformed("angles lie within -360..360 degrees");
  setting.min = static_cast<float>(*lo / kDegPerRad);
  setting.max = static_cast<float>(*hi / kDegPerRad);
  return setting;
}

std::shared_ptr<AuthoringCommands> AddAuthoringCommands(CLI::App& app, const std::string& library,
                                                        bool& json, std::function<int()>& run) {
  auto args = std::make_shared<AuthoringCommands>();
  AuthoringCommands& a = *args;
  auto* limits = app.add_subcommand(
      "limits", "show or set a skeleton's joint limits (degrees; import --limits applies them)");
  limits->add_option("skeleton", a.limits_target, "skeleton #id (or id), or a clip that uses it")
      ->required();
  limits->add_option("--set", a.limits_set,
                     "JOINT:AXIS=MIN..MAX: one axis's range in degrees (axis x, y or z; the "
                     "joint's other axes are kept; repeatable)");
  limits->add_option("--order", a.limits_order,
                     "Euler order of limits --set gives a joint that has none (default ZXY)");
  limits->add_option("--clear", a.limits_clear, "remove a joint's limits (repeatable)");
  limits->add_option("--from", a.limits_from,
                     "a skeleton document (.skeleton.json): the limits of every joint it lists");
  AddJsonFlag(*limits, json);
  limits->callback(
      [&run, &library, &json, &a] { run = [&] { return CmdLimits(library, json, a); }; });
  return args;
}

void AddImportLimitsOption(CLI::App& import, std::string& policy) {
  import
      .add_option("--limits", policy,
                  "clips outside their skeleton's joint limits: report (store them, print a "
                  "summary; the default), clamp (clamp, store, print what was clamped) or "
                  "reject (the file fails, nothing of it is stored)")
      ->check(CLI::IsMember({"report", "clamp", "reject"}));
}

void AddWorkLimitOptions(CLI::App& command, WorkLimits& limits) {
  const WorkLimits defaults;
  command
      .add_option("--max-fps", limits.max_fps,
                  "most frames per second of one clip (default " +
                      std::to_string(static_cast<int>(defaults.max_fps)) + ")")
      ->check(CLI::Range(1.0, 1e6));
  command
      .add_option("--max-frames", limits.max_frames,
                  "most frames of one clip (default " + std::to_string(defaults.max_frames) + ")")
      ->check(CLI::Range(int64_t{1}, int64_t{100'000'000}));
  command
      .add_option(
          "--max-joints", limits.max_joints,
          "most joints of one skeleton (default " + std::to_string(defaults.max_joints) + ")")
      ->check(CLI::Range(1, 100'000));
  command
      .add_option(
          "--max-samples", limits.max_samples,
          "most frames x joints of one clip (default " + std::to_string(defaults.max_samples) + ")")
      ->check(CLI::Range(int64_t{1}, int64_t{2'000'000'000}));
  command
      .add_option(
          "--max-keys", limits.max_keys,
          "most keys of one authored clip (default " + std::to_string(defaults.max_keys) + ")")
      ->check(CLI::Range(int64_t{1}, int64_t{100'000'000}));
}

}  // namespace motionkb
