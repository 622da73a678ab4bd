#include "exporters/json_clip_writer.h"

#include <charconv>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "base/angles.h"
#include "base/json_text.h"

namespace motionkb {
namespace {

using nlohmann::json;

// Shortest text that reads back (as a double, then a float, as the reader does) as `value`.
void AppendFloat(std::string& out, float value) {
  if (value == 0.0f) {
    out += std::signbit(value) ? "-0.0" : "0";  // "-0" would read as the integer 0
    return;
  }
  AppendFloatText(out, value);
}

void AppendDouble(std::string& out, double value) {
  if (value == 0.0) {
    out += std::signbit(value) ? "-0.0" : "0";
    return;
  }
  char buffer[40];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, end);
}

// A radian angle as degrees: the shortest float text when it reads back to the same float,
// else the exact double.
void AppendDegrees(std::string& out, float radians) {
  const double degrees = static_cast<double>(radians) * kDegPerRad;
  const auto as_float = static_cast<float>(degrees);
  if (static_cast<float>(static_cast<double>(as_float) / kDegPerRad) == radians) {
    AppendFloat(out, as_float);
  } else {
    AppendDouble(out, degrees);
  }
}

void AppendString(std::string& out, std::string_view text) {
  out += JsonText(json(std::string(text)));
}

void AppendVec3(std::string& out, const glm::vec3& v) {
  out += '[';
  AppendFloat(out, v.x);
  out += ", ";
  AppendFloat(out, v.y);
  out += ", ";
  AppendFloat(out, v.z);
  out += ']';
}

void AppendQuat(std::string& out, const glm::quat& q) {
  out += '[';
  AppendFloat(out, q.x);
  out += ", ";
  AppendFloat(out, q.y);
  out += ", ";
  AppendFloat(out, q.z);
  out += ", ";
  AppendFloat(out, q.w);
  out += ']';
}

// Fields at `indent` spaces: `"key": ` with a comma before every field but the first.
class ObjectWriter {
 public:
  ObjectWriter(std::string& out, int indent) : out_(out), indent_(indent) {}
  std::string& Key(std::string_view key) {
    out_ += first_ ? "\n" : ",\n";
    first_ = false;
    out_.append(static_cast<size_t>(indent_), ' ');
    AppendString(out_, key);
    out_ += ": ";
    return out_;
  }
  // Closes the object (the caller wrote its '{').
  void Close() {
    out_ += '\n';
    out_.append(static_cast<size_t>(indent_ - 2), ' ');
    out_ += '}';
  }

 private:
  std::string& out_;
  int indent_;
  bool first_ = true;
};

void AppendSkeleton(std::string& out, const Skeleton& skeleton, bool document, int indent) {
  out += '{';
  ObjectWriter fields(out, indent);
  if (document) {
    AppendString(fields.Key("format"), kJsonSkeletonFormat);
    fields.Key("version") += std::to_string(kJsonFormatVersion);
  }
  AppendString(fields.Key("name"), skeleton.name);
  if (skeleton.unit_scale != 1.0f) AppendFloat(fields.Key("unit_scale"), skeleton.unit_scale);
  const std::string pad(static_cast<size_t>(indent) + 2, ' ');
  std::string& joints = fields.Key("joints");
  joints += '[';
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    out += j == 0 ? "\n" : ",\n";
    out += pad;
    out += "{\"name\": ";
    AppendString(out, joint.name);
    out += ", \"parent\": ";
    if (joint.parent < 0) {
      out += "null";
    } else {
      AppendString(out, skeleton.joints[static_cast<size_t>(joint.parent)].name);
    }
    out += ", \"offset\": ";
    AppendVec3(out, joint.offset);
    if (joint.limits) {
      out += ", \"limits\": {\"order\": ";
      AppendString(out, EulerOrderName(joint.limits->order));
      for (int pass = 0; pass < 2; ++pass) {
        out += pass == 0 ? ", \"min_deg\": [" : "], \"max_deg\": [";
        const glm::vec3& angles = pass == 0 ? joint.limits->min : joint.limits->max;
        for (int i = 0; i < 3; ++i) {
          if (i > 0) out += ", ";
          AppendDegrees(out, angles[i]);
        }
      }
      out += "]}";
    }
    out += '}';
  }
  out += '\n';
  out.append(static_cast<size_t>(indent), ' ');
  out += ']';
  if (!skeleton.end_sites.empty()) {
    std::string& sites = fields.Key("end_sites");
    sites += '[';
    for (size_t s = 0; s < skeleton.end_sites.size(); ++s) {
      const EndSite& site = skeleton.end_sites[s];
      out += s == 0 ? "\n" : ",\n";
      out += pad;
      out += "{\"parent\": ";
      AppendString(out, skeleton.joints[static_cast<size_t>(site.parent)].name);
      out += ", \"offset\": ";
      AppendVec3(out, site.offset);
      out += '}';
    }
    out += '\n';
    out.append(static_cast<size_t>(indent), ' ');
    out += ']';
  }
  fields.Close();
}

// The fields every clip document starts with, up to and including "skeleton".
void AppendHeader(ObjectWriter& fields, std::string& out, const Skeleton& skeleton,
                  const std::string& name, const std::string& group, const std::string& description,
                  const std::map<std::string, std::string>& tags, double fps,
                  const JsonExportOptions& options) {
  AppendString(fields.Key("format"), kJsonClipFormat);
  fields.Key("version") += std::to_string(kJsonFormatVersion);
  AppendString(fields.Key("name"), name);
  AppendString(fields.Key("group"), group);
  if (!description.empty()) AppendString(fields.Key("description"), description);
  std::string& tag_text = fields.Key("tags");
  tag_text += '{';
  bool first = true;
  for (const auto& [key, value] : tags) {
    if (!first) out += ", ";
    first = false;
    AppendString(out, key);
    out += ": ";
    AppendString(out, value);
  }
  out += '}';
  AppendDouble(fields.Key("fps"), fps);
  std::string& skeleton_text = fields.Key("skeleton");
  if (options.skeleton_reference.empty()) {
    AppendSkeleton(skeleton_text, skeleton, false, 4);
  } else {
    AppendString(skeleton_text, options.skeleton_reference);
  }
}

}  // namespace

Status WriteJsonClip(const Skeleton& skeleton, const Clip& clip, const JsonExportOptions& options,
                     std::string& out) {
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(skeleton));
  out.clear();
  out.reserve(static_cast<size_t>(clip.frame_count()) *
              (static_cast<size_t>(clip.joint_count) * (clip.has_translations() ? 80 : 40) + 40));
  out += '{';
  ObjectWriter fields(out, 2);
  AppendHeader(fields, out, skeleton, clip.name, clip.group, clip.description, clip.tags, clip.fps,
               options);
  std::string& frames = fields.Key("frames");
  frames += '{';
  ObjectWriter frame_fields(out, 4);
  const auto joints = static_cast<size_t>(clip.joint_count);
  const auto count = static_cast<size_t>(clip.frame_count());
  std::string& roots = frame_fields.Key("root_positions");
  roots += '[';
  for (size_t f = 0; f < count; ++f) {
    out += f == 0 ? "\n      " : ",\n      ";
    AppendVec3(out, clip.root_positions[f]);
  }
  out += "\n    ]";
  std::string& rotations = frame_fields.Key("rotations");
  rotations += '[';
  for (size_t f = 0; f < count; ++f) {
    out += f == 0 ? "\n      [" : ",\n      [";
    for (size_t j = 0; j < joints; ++j) {
      if (j > 0) out += ", ";
      AppendQuat(out, clip.rotations[f * joints + j]);
    }
    out += ']';
  }
  out += "\n    ]";
  if (clip.has_translations()) {
    std::string& translations = frame_fields.Key("translations");
    translations += '[';
    for (size_t f = 0; f < count; ++f) {
      out += f == 0 ? "\n      [" : ",\n      [";
      for (size_t j = 0; j < joints; ++j) {
        if (j > 0) out += ", ";
        AppendVec3(out, clip.translations[f * joints + j]);
      }
      out += ']';
    }
    out += "\n    ]";
  }
  frame_fields.Close();
  fields.Close();
  out += '\n';
  return Status::Ok();
}

Status WriteJsonKeyframeClip(const Skeleton& skeleton, const KeyframeClip& keys,
                             const JsonExportOptions& options, std::string& out) {
  if (keys.rotation_keys.size() != skeleton.joints.size()) {
    return Status::InvalidArgument(
        "keyframe clip '" + keys.name + "' has " + std::to_string(keys.rotation_keys.size()) +
        " joint tracks, its skeleton " + std::to_string(skeleton.joints.size()) + " joints");
  }
  if (!(keys.fps > 0.0) || !(keys.duration > 0.0)) {
    return Status::InvalidArgument("keyframe clip '" + keys.name +
                                   "': fps and duration must be above 0");
  }
  out.clear();
  out += '{';
  ObjectWriter fields(out, 2);
  AppendHeader(fields, out, skeleton, keys.name, keys.group, keys.description, keys.tags, keys.fps,
               options);
  std::string& body = fields.Key("keys");
  body += '{';
  ObjectWriter key_fields(out, 4);
  AppendDouble(key_fields.Key("duration"), keys.duration);
  key_fields.Key("loop") += keys.loop ? "true" : "false";
  if (keys.clamp_to_limits) key_fields.Key("clamp_to_limits") += "true";
  if (!keys.root_keys.empty()) {
    std::string& root = key_fields.Key("root");
    root += '[';
    for (size_t k = 0; k < keys.root_keys.size(); ++k) {
      out += k == 0 ? "\n      {\"t\": " : ",\n      {\"t\": ";
      AppendDouble(out, keys.root_keys[k].time);
      out += ", \"position\": ";
      AppendVec3(out, keys.root_keys[k].position);
      out += '}';
    }
    out += "\n    ]";
  }
  std::string& joints = key_fields.Key("joints");
  joints += '{';
  ObjectWriter tracks(out, 6);
  bool any = false;
  for (size_t j = 0; j < keys.rotation_keys.size(); ++j) {
    const std::vector<RotationKey>& track = keys.rotation_keys[j];
    if (track.empty()) continue;
    any = true;
    std::string& text = tracks.Key(skeleton.joints[j].name);
    text += "{\"keys\": [";
    for (size_t k = 0; k < track.size(); ++k) {
      out += k == 0 ? "\n        {\"t\": " : ",\n        {\"t\": ";
      AppendDouble(out, track[k].time);
      out += ", \"rotation\": ";
      AppendQuat(out, track[k].rotation);
      out += '}';
    }
    out += "\n      ]}";
  }
  if (any) {
    tracks.Close();
  } else {
    out += '}';
  }
  key_fields.Close();
  fields.Close();
  out += '\n';
  return Status::Ok();
}

Status WriteJsonSkeleton(const Skeleton& skeleton, std::string& out) {
  MOTIONKB_RETURN_IF_ERROR(skeleton.Validate());
  out.clear();
  AppendSkeleton(out, skeleton, true, 2);
  out += '\n';
  return Status::Ok();
}

}  // namespace motionkb
