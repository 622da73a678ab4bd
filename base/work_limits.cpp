#include "base/work_limits.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace motionkb {
namespace {

std::string Number(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.10g", value);
  return text;
}

Status Over(std::string_view what, const std::string& amount, const std::string& limit,
            std::string_view flag) {
  std::string message(what);
  if (!message.empty()) message += ": ";
  message += amount + " is above the limit of " + limit + " (" + std::string(flag) + ")";
  return Status::InvalidArgument(std::move(message));
}

}  // namespace

Status WorkLimits::CheckFps(double fps, std::string_view what) const {
  if (!(fps <= max_fps)) return Over(what, Number(fps) + " fps", Number(max_fps), "--max-fps");
  return Status::Ok();
}

Status WorkLimits::CheckJoints(int64_t joints, std::string_view what) const {
  if (joints > max_joints) {
    return Over(what, std::to_string(joints) + " joints", std::to_string(max_joints),
                "--max-joints");
  }
  return Status::Ok();
}

Status WorkLimits::CheckFrames(double frames, int64_t joints, std::string_view what) const {
  if (!(frames <= static_cast<double>(max_frames))) {
    return Over(what, Number(std::ceil(frames)) + " frames", std::to_string(max_frames),
                "--max-frames");
  }
  const double samples = frames * static_cast<double>(joints);
  if (!(samples <= static_cast<double>(max_samples))) {
    return Over(what, Number(std::ceil(frames)) + " frames x " + std::to_string(joints) + " joints",
                std::to_string(max_samples) + " samples", "--max-samples");
  }
  return Status::Ok();
}

Status WorkLimits::CheckKeys(int64_t keys, std::string_view what) const {
  if (keys > max_keys) {
    return Over(what, std::to_string(keys) + " keys", std::to_string(max_keys), "--max-keys");
  }
  return Status::Ok();
}

}  // namespace motionkb
