#include "importers/json_clip.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>
#include <vector>

#include "base/angles.h"
#include "base/content_hash.h"
#include "base/file_bytes.h"
#include "base/json_document.h"
#include "base/json_text.h"
#include "importers/csv_table.h"
#include "motion/group_path.h"

namespace motionkb {
namespace {

using nlohmann::json;

using Path = JsonPath;

// Field checks of one document; every error is "label: path: what" (the generic ones are
// JsonFieldReader's).
class DocumentReader : public JsonFieldReader {
 public:
  using JsonFieldReader::JsonFieldReader;

  Status GetFloat(const json& value, const Path& path, float* out) const {
    double d = 0.0;
    MOTIONKB_RETURN_IF_ERROR(GetDouble(value, path, &d));
    *out = static_cast<float>(d);
    if (!std::isfinite(*out)) return Error(path, NumberText(d) + " does not fit a float");
    return Status::Ok();
  }
  // An array of exactly `n` numbers.
  Status GetFloats(const json& value, const Path& path, int n, const char* what, float* out) const {
    if (!value.is_array()) return Expected(path, what, value);
    if (value.size() != static_cast<size_t>(n)) {
      return Error(path, std::string("expected ") + what + ", found " +
                             std::to_string(value.size()) + " number" +
                             (value.size() == 1 ? "" : "s"));
    }
    for (int i = 0; i < n; ++i) {
      MOTIONKB_RETURN_IF_ERROR(GetFloat(value[static_cast<size_t>(i)], path.At(i), &out[i]));
    }
    return Status::Ok();
  }
  Status GetVec3(const json& value, const Path& path, glm::vec3* out) const {
    float v[3] = {};
    MOTIONKB_RETURN_IF_ERROR(GetFloats(value, path, 3, "an array of 3 numbers", v));
    *out = glm::vec3(v[0], v[1], v[2]);
    return Status::Ok();
  }
  // [x, y, z, w], unit length (within the tolerance Clip::Validate allows); kept as given.
  Status GetQuat(const json& value, const Path& path, glm::quat* out) const {
    float v[4] = {};
    MOTIONKB_RETURN_IF_ERROR(GetFloats(value, path, 4, "a quaternion [x, y, z, w]", v));
    const glm::quat q(v[3], v[0], v[1], v[2]);
    const float norm2 = glm::dot(q, q);
    if (std::abs(norm2 - 1.0f) > 1e-3f) {
      return Error(path, "not a unit quaternion (length " + NumberText(std::sqrt(norm2)) + ")");
    }
    *out = q;
    return Status::Ok();
  }
  Status GetOrder(const json& value, const Path& path, EulerOrder* out) const {
    std::string text;
    MOTIONKB_RETURN_IF_ERROR(GetString(value, path, &text));
    const auto order = ParseEulerOrder(text);
    if (!order) {
      return Error(path,
                   "unknown Euler order '" + text + "' (expected XYZ, XZY, YXZ, YZX, ZXY or ZYX)");
    }
    *out = *order;
    return Status::Ok();
  }
  // "format" and "version" of a document of `format`, those of them that are present (checked
  // before the other fields, so that a document of the other kind is named as such).
  Status CheckFormat(const json& root, std::string_view format) const {
    if (!root.is_object()) return Expected(Path{}, "an object", root);
    if (!root.contains("format")) return Status::Ok();
    std::string found;
    MOTIONKB_RETURN_IF_ERROR(GetString(root["format"], Path{}.Field("format"), &found));
    if (found != format) {
      std::string hint;
      if (found == kJsonSkeletonFormat) hint = " (this is a skeleton document, not a clip)";
      if (found == kJsonClipFormat) hint = " (this is a clip document, not a skeleton)";
      return Error(Path{}.Field("format"),
                   "expected \"" + std::string(format) + "\", found \"" + found + "\"" + hint);
    }
    if (!root.contains("version")) return Status::Ok();
    const json& version = root["version"];
    if (!version.is_number()) return Expected(Path{}.Field("version"), "the number 1", version);
    if (version.get<double>() != kJsonFormatVersion) {  // 1.0 is 1, as JSON Schema has it
      return Error(Path{}.Field("version"), "version " + NumberText(version.get<double>()) +
                                                " is not supported (this build reads version 1)");
    }
    return Status::Ok();
  }

  Status ReadLimits(const json& value, const Path& path, JointLimits* out) const {
    MOTIONKB_RETURN_IF_ERROR(
        CheckObject(value, path, {"order", "min_deg", "max_deg"}, {"min_deg", "max_deg"}));
    JointLimits limits;
    if (value.contains("order")) {
      MOTIONKB_RETURN_IF_ERROR(GetOrder(value["order"], path.Field("order"), &limits.order));
    }
    double lo[3] = {};
    double hi[3] = {};
    for (int pass = 0; pass < 2; ++pass) {
      const std::string_view field = pass == 0 ? "min_deg" : "max_deg";
      const json& angles = value[field];
      const Path angles_path = path.Field(field);
      if (!angles.is_array()) return Expected(angles_path, "an array of 3 angles", angles);
      if (angles.size() != 3) {
        return Error(angles_path, "expected 3 angles (one per axis of the order), found " +
                                      std::to_string(angles.size()));
      }
      for (int i = 0; i < 3; ++i) {
        double* slot = pass == 0 ? &lo[i] : &hi[i];
        MOTIONKB_RETURN_IF_ERROR(
            GetDouble(angles[static_cast<size_t>(i)], angles_path.At(i), slot));
      }
    }
    for (int i = 0; i < 3; ++i) {
      if (lo[i] > hi[i]) {
        return Error(path, "min_deg[" + std::to_string(i) + "] " + NumberText(lo[i]) +
                               " is above max_deg[" + std::to_string(i) + "] " + NumberText(hi[i]));
      }
      limits.min[i] = static_cast<float>(lo[i] / kDegPerRad);
      limits.max[i] = static_cast<float>(hi[i] / kDegPerRad);
    }
    *out = limits;
    return Status::Ok();
  }

  // An inline skeleton or the body of a skeleton document (`document`: format and version
  // are allowed and required).
  Status ReadSkeleton(const json& value, const Path& path, bool document, Skeleton* out) const {
    std::vector<std::string_view> allowed = {"name", "unit_scale", "joints", "end_sites"};
    std::vector<std::string_view> required = {"joints"};
    if (document) {
      allowed.insert(allowed.begin(), {"format", "version"});
      required.insert(required.begin(), {"format", "version"});
    }
    if (document) MOTIONKB_RETURN_IF_ERROR(CheckFormat(value, kJsonSkeletonFormat));
    MOTIONKB_RETURN_IF_ERROR(CheckObject(value, path, allowed, required));
    Skeleton skeleton;
    if (value.contains("name")) {
      MOTIONKB_RETURN_IF_ERROR(GetString(value["name"], path.Field("name"), &skeleton.name));
    }
    if (value.contains("unit_scale")) {
      double scale = 0.0;
      MOTIONKB_RETURN_IF_ERROR(GetPositive(value["unit_scale"], path.Field("unit_scale"), &scale));
      skeleton.unit_scale = static_cast<float>(scale);
    }
    const json& joints = value["joints"];
    const Path joints_path = path.Field("joints");
    if (!joints.is_array()) return Expected(joints_path, "an array of joints", joints);
    if (joints.empty()) return Error(joints_path, "a skeleton needs at least one joint");
    std::map<std::string, int, std::less<>> index_of;
    for (size_t j = 0; j < joints.size(); ++j) {
      const json& item = joints[j];
      const Path at = joints_path.At(j);
      MOTIONKB_RETURN_IF_ERROR(CheckObject(item, at, {"name", "parent", "offset", "limits"},
                                           {"name", "parent", "offset"}));
      Joint joint;
      MOTIONKB_RETURN_IF_ERROR(GetString(item["name"], at.Field("name"), &joint.name));
      if (joint.name.empty()) return Error(at.Field("name"), "a joint needs a name");
      const json& parent = item["parent"];
      if (parent.is_null()) {
        if (j != 0) {
          return Error(at.Field("parent"),
                       "only the first joint (the root) has a null parent; name this one's");
        }
      } else {
        std::string parent_name;
        if (!parent.is_string())
          return Expected(at.Field("parent"), "a joint name or null", parent);
        parent_name = parent.get<std::string>();
        if (j == 0) {
          return Error(at.Field("parent"), "the first joint is the root: its parent is null");
        }
        const auto found = index_of.find(parent_name);
        if (found == index_of.end()) {
          return Error(at.Field("parent"), "no joint named '" + parent_name +
                                               "' comes before this one (parents come first)");
        }
        joint.parent = found->second;
      }
      MOTIONKB_RETURN_IF_ERROR(GetVec3(item["offset"], at.Field("offset"), &joint.offset));
      if (item.contains("limits")) {
        JointLimits limits;
        MOTIONKB_RETURN_IF_ERROR(ReadLimits(item["limits"], at.Field("limits"), &limits));
        joint.limits = limits;
      }
      if (!index_of.try_emplace(joint.name, static_cast<int>(j)).second) {
        return Error(at.Field("name"), "joint '" + joint.name + "' is listed twice");
      }
      skeleton.joints.push_back(std::move(joint));
    }
    if (value.contains("end_sites")) {
      const json& sites = value["end_sites"];
      const Path sites_path = path.Field("end_sites");
      if (!sites.is_array()) return Expected(sites_path, "an array of end sites", sites);
      for (size_t s = 0; s < sites.size(); ++s) {
        const Path at = sites_path.At(s);
        MOTIONKB_RETURN_IF_ERROR(
            CheckObject(sites[s], at, {"parent", "offset"}, {"parent", "offset"}));
        std::string parent;
        MOTIONKB_RETURN_IF_ERROR(GetString(sites[s]["parent"], at.Field("parent"), &parent));
        const auto found = index_of.find(parent);
        if (found == index_of.end()) {
          return Error(at.Field("parent"), "no joint named '" + parent + "'");
        }
        EndSite site;
        site.parent = found->second;
        MOTIONKB_RETURN_IF_ERROR(GetVec3(sites[s]["offset"], at.Field("offset"), &site.offset));
        skeleton.end_sites.push_back(site);
      }
    }
    Status valid = skeleton.Validate();
    if (!valid.ok()) return Error(path, valid.message());
    *out = std::move(skeleton);
    return Status::Ok();
  }

  Status ReadFrames(const json& value, const Path& path, const Skeleton& skeleton,
                    Clip* clip) const {
    MOTIONKB_RETURN_IF_ERROR(CheckObject(value, path,
                                         {"root_positions", "rotations", "translations"},
                                         {"root_positions", "rotations"}));
    const size_t joints = skeleton.joints.size();
    const json& roots = value["root_positions"];
    const Path roots_path = path.Field("root_positions");
    if (!roots.is_array()) return Expected(roots_path, "an array of positions", roots);
    if (roots.empty()) return Error(roots_path, "a clip needs at least one frame");
    const size_t frames = roots.size();
    clip->root_positions.resize(frames);
    for (size_t f = 0; f < frames; ++f) {
      MOTIONKB_RETURN_IF_ERROR(GetVec3(roots[f], roots_path.At(f), &clip->root_positions[f]));
    }
    const json& rotations = value["rotations"];
    const Path rotations_path = path.Field("rotations");
    if (!rotations.is_array()) return Expected(rotations_path, "an array of frames", rotations);
    if (rotations.size() != frames) {
      return Error(rotations_path, "has " + std::to_string(rotations.size()) +
                                       " frames, but root_positions has " + std::to_string(frames));
    }
    clip->rotations.resize(frames * joints);
    for (size_t f = 0; f < frames; ++f) {
      const json& frame = rotations[f];
      const Path frame_path = rotations_path.At(f);
      if (!frame.is_array()) return Expected(frame_path, "an array of rotations", frame);
      if (frame.size() != joints) {
        return Error(frame_path, "expected " + std::to_string(joints) +
                                     " rotations (one per joint of the skeleton), found " +
                                     std::to_string(frame.size()));
      }
      for (size_t j = 0; j < joints; ++j) {
        MOTIONKB_RETURN_IF_ERROR(
            GetQuat(frame[j], frame_path.At(j), &clip->rotations[f * joints + j]));
      }
    }
    if (value.contains("translations")) {
      const json& translations = value["translations"];
      const Path translations_path = path.Field("translations");
      if (!translations.is_array()) {
        return Expected(translations_path, "an array of frames", translations);
      }
      if (translations.size() != frames) {
        return Error(translations_path, "has " + std::to_string(translations.size()) +
                                            " frames, but root_positions has " +
                                            std::to_string(frames));
      }
      clip->translations.resize(frames * joints);
      for (size_t f = 0; f < frames; ++f) {
        const json& frame = translations[f];
        const Path frame_path = translations_path.At(f);
        if (!frame.is_array()) return Expected(frame_path, "an array of translations", frame);
        if (frame.size() != joints) {
          return Error(frame_path, "expected " + std::to_string(joints) +
                                       " translations (one per joint of the skeleton), found " +
                                       std::to_string(frame.size()));
        }
        for (size_t j = 0; j < joints; ++j) {
          MOTIONKB_RETURN_IF_ERROR(
              GetVec3(frame[j], frame_path.At(j), &clip->translations[f * joints + j]));
        }
      }
    }
    clip->joint_count = static_cast<int>(joints);
    return Status::Ok();
  }

  // A key's time: a number in [0, duration] after `previous` (NaN for the first key).
  Status GetKeyTime(const json& value, const Path& path, double duration, double previous,
                    double* out) const {
    MOTIONKB_RETURN_IF_ERROR(GetDouble(value, path, out));
    if (*out < 0.0 || *out > duration) {
      return Error(path,
                   NumberText(*out) + " is outside the clip [0, " + NumberText(duration) + "]");
    }
    if (!std::isnan(previous) && !(*out > previous)) {
      return Error(path, NumberText(*out) + " is not after the previous key's " +
                             NumberText(previous) + " (key times ascend)");
    }
    return Status::Ok();
  }

  Status ReadKeys(const json& value, const Path& path, const Skeleton& skeleton,
                  KeyframeClip* keys) const {
    MOTIONKB_RETURN_IF_ERROR(CheckObject(
        value, path, {"duration", "loop", "clamp_to_limits", "root", "joints"}, {"duration"}));
    MOTIONKB_RETURN_IF_ERROR(
        GetPositive(value["duration"], path.Field("duration"), &keys->duration));
    if (value.contains("loop")) {
      const json& loop = value["loop"];
      if (!loop.is_boolean()) return Expected(path.Field("loop"), "true or false", loop);
      keys->loop = loop.get<bool>();
    }
    if (value.contains("clamp_to_limits")) {  // the bake clamps into joint limits (authoring.md)
      const json& clamp = value["clamp_to_limits"];
      if (!clamp.is_boolean()) {
        return Expected(path.Field("clamp_to_limits"), "true or false", clamp);
      }
      keys->clamp_to_limits = clamp.get<bool>();
    }
    keys->rotation_keys.assign(skeleton.joints.size(), {});
    if (value.contains("root")) {
      const json& root = value["root"];
      const Path root_path = path.Field("root");
      if (!root.is_array()) return Expected(root_path, "an array of keys", root);
      double previous = std::nan("");
      for (size_t k = 0; k < root.size(); ++k) {
        const Path at = root_path.At(k);
        MOTIONKB_RETURN_IF_ERROR(CheckObject(root[k], at, {"t", "position"}, {"t", "position"}));
        PositionKey key;
        MOTIONKB_RETURN_IF_ERROR(
            GetKeyTime(root[k]["t"], at.Field("t"), keys->duration, previous, &key.time));
        MOTIONKB_RETURN_IF_ERROR(GetVec3(root[k]["position"], at.Field("position"), &key.position));
        previous = key.time;
        keys->root_keys.push_back(key);
      }
    }
    if (value.contains("joints")) {
      const json& joints = value["joints"];
      const Path joints_path = path.Field("joints");
      if (!joints.is_object()) return Expected(joints_path, "an object of joint tracks", joints);
      for (const auto& item : joints.items()) {
        const Path track_path = joints_path.Field(item.key());
        const int joint = skeleton.FindJoint(item.key());
        if (joint < 0) {
          return Error(track_path, "the skeleton has no joint named '" + item.key() + "'");
        }
        const json& track = item.value();
        MOTIONKB_RETURN_IF_ERROR(CheckObject(track, track_path, {"order", "keys"}, {"keys"}));
        EulerOrder order = EulerOrder::kZXY;
        if (track.contains("order")) {
          MOTIONKB_RETURN_IF_ERROR(GetOrder(track["order"], track_path.Field("order"), &order));
        }
        const json& list = track["keys"];
        const Path list_path = track_path.Field("keys");
        if (!list.is_array()) return Expected(list_path, "an array of keys", list);
        std::vector<RotationKey>& out = keys->rotation_keys[static_cast<size_t>(joint)];
        double previous = std::nan("");
        for (size_t k = 0; k < list.size(); ++k) {
          const json& entry = list[k];
          const Path at = list_path.At(k);
          MOTIONKB_RETURN_IF_ERROR(CheckObject(entry, at, {"t", "rotation", "euler_deg"}, {"t"}));
          RotationKey key;
          MOTIONKB_RETURN_IF_ERROR(
              GetKeyTime(entry["t"], at.Field("t"), keys->duration, previous, &key.time));
          const bool quat = entry.contains("rotation");
          const bool euler = entry.contains("euler_deg");
          if (quat == euler) {
            return Error(at, quat ? "give rotation or euler_deg, not both"
                                  : "missing rotation [x, y, z, w] or euler_deg [a0, a1, a2]");
          }
          if (quat) {
            MOTIONKB_RETURN_IF_ERROR(
                GetQuat(entry["rotation"], at.Field("rotation"), &key.rotation));
          } else {
            const json& angles = entry["euler_deg"];
            const Path angles_path = at.Field("euler_deg");
            if (!angles.is_array()) return Expected(angles_path, "an array of 3 angles", angles);
            if (angles.size() != 3) {
              return Error(angles_path, "expected 3 angles (in the track's order " +
                                            std::string(EulerOrderName(order)) + "), found " +
                                            std::to_string(angles.size()));
            }
            glm::vec3 radians;
            for (int i = 0; i < 3; ++i) {
              double deg = 0.0;
              MOTIONKB_RETURN_IF_ERROR(
                  GetDouble(angles[static_cast<size_t>(i)], angles_path.At(i), &deg));
              radians[i] = static_cast<float>(deg / kDegPerRad);
            }
            key.rotation = glm::normalize(QuatFromEuler(order, radians));
          }
          previous = key.time;
          out.push_back(key);
        }
      }
    }
    return Status::Ok();
  }
};

std::string FileName(const std::string& label) {
  return std::filesystem::path(label).filename().string();
}

// The fields a clip document gives its clip, dense or keyed.
struct ClipFields {
  std::string name, group, description;
  std::map<std::string, std::string> tags;
  double fps = 0.0;
};

// The fields on the form the document's motion takes (Clip for frames, KeyframeClip for keys).
template <class Motion>
void SetClipFields(const ClipFields& fields, int64_t skeleton_id, Motion& out) {
  out.name = fields.name;
  out.group = fields.group;
  out.description = fields.description;
  out.tags = fields.tags;
  out.fps = fields.fps;
  out.skeleton_id = skeleton_id;
}

// name, group (normalized), description, tags and fps of the document `root`.
Status ReadClipFields(const DocumentReader& reader, const json& root, const WorkLimits& limits,
                      ClipFields& fields) {
  const Path top;
  MOTIONKB_RETURN_IF_ERROR(reader.GetString(root["name"], top.Field("name"), &fields.name));
  if (fields.name.empty()) return reader.Error(top.Field("name"), "a clip needs a name");
  if (root.contains("group")) {
    MOTIONKB_RETURN_IF_ERROR(reader.GetString(root["group"], top.Field("group"), &fields.group));
    auto normalized = NormalizeGroupPath(fields.group);
    if (!normalized.ok()) return reader.Error(top.Field("group"), normalized.status().message());
    fields.group = *normalized;
  }
  if (root.contains("description")) {
    MOTIONKB_RETURN_IF_ERROR(
        reader.GetString(root["description"], top.Field("description"), &fields.description));
  }
  if (root.contains("tags")) {
    const json& object = root["tags"];
    const Path tags_path = top.Field("tags");
    if (!object.is_object()) return reader.Expected(tags_path, "an object of strings", object);
    for (const auto& item : object.items()) {
      if (item.key().empty()) return reader.Error(tags_path, "a tag needs a key");
      std::string value;
      MOTIONKB_RETURN_IF_ERROR(reader.GetString(item.value(), tags_path.Field(item.key()), &value));
      fields.tags[item.key()] = std::move(value);
    }
  }
  MOTIONKB_RETURN_IF_ERROR(reader.GetPositive(root["fps"], top.Field("fps"), &fields.fps));
  if (Status s = limits.CheckFps(fields.fps, ""); !s.ok())
    return reader.Error(top.Field("fps"), s.message());
  return Status::Ok();
}

// The document's skeleton into out.skeleton: a reference the resolver resolves, or inline.
Status ReadClipSkeleton(const DocumentReader& reader, const json& root,
                        const SkeletonResolver& resolver, JsonClip& out) {
  const json& skeleton = root["skeleton"];
  const Path top;
  const Path skeleton_path = top.Field("skeleton");
  if (skeleton.is_string()) {
    out.skeleton_reference = skeleton.get<std::string>();
    if (out.skeleton_reference.empty()) {
      return reader.Error(skeleton_path, "an empty skeleton reference");
    }
    if (!resolver) {
      return reader.Error(skeleton_path, "refers to skeleton '" + out.skeleton_reference +
                                             "', and nothing here can resolve references");
    }
    auto resolved = resolver(out.skeleton_reference);
    if (!resolved.ok()) {
      return Status(resolved.status().code(),
                    reader.label() + ": skeleton: " + resolved.status().message());
    }
    out.skeleton = std::move(resolved).value();
  } else if (skeleton.is_object()) {
    MOTIONKB_RETURN_IF_ERROR(reader.ReadSkeleton(skeleton, skeleton_path, false, &out.skeleton));
    // An unnamed inline skeleton is called after its root joint, as BVH rigs are.
    if (out.skeleton.name.empty()) out.skeleton.name = out.skeleton.joints.front().name;
  } else {
    return reader.Expected(skeleton_path, "a reference (string) or an inline skeleton (object)",
                           skeleton);
  }
  return Status::Ok();
}

// The document's dense frames into out.clip.
Status ReadDenseClip(const DocumentReader& reader, const json& root, const ClipFields& fields,
                     const WorkLimits& limits, JsonClip& out) {
  const Path top;
  const int64_t joints = out.skeleton.joint_count();
  Clip clip;
  SetClipFields(fields, out.skeleton.id, clip);
  clip.source_file = out.source_file;
  clip.content_hash = out.content_hash;
  if (root["frames"].is_array()) {
    if (Status s = limits.CheckFrames(static_cast<double>(root["frames"].size()), joints, "");
        !s.ok()) {
      return reader.Error(top.Field("frames"), s.message());
    }
  }
  MOTIONKB_RETURN_IF_ERROR(
      reader.ReadFrames(root["frames"], top.Field("frames"), out.skeleton, &clip));
  Status valid = clip.Validate(out.skeleton);
  if (!valid.ok()) return reader.Error(top.Field("frames"), valid.message());
  out.clip = std::move(clip);
  return Status::Ok();
}

// The document's keys into out.keys, checked against the limits before anything is baked.
Status ReadKeyedClip(const DocumentReader& reader, const json& root, const ClipFields& fields,
                     const WorkLimits& limits, JsonClip& out) {
  const Path top;
  const int64_t joints = out.skeleton.joint_count();
  KeyframeClip keys;
  SetClipFields(fields, out.skeleton.id, keys);
  MOTIONKB_RETURN_IF_ERROR(reader.ReadKeys(root["keys"], top.Field("keys"), out.skeleton, &keys));
  // Checked before anything is baked: duration x fps frames of every joint.
  if (Status s = limits.CheckFrames(keys.duration * fields.fps + 1.0, joints, ""); !s.ok()) {
    return reader.Error(top.Field("keys").Field("duration"), s.message());
  }
  int64_t key_count = static_cast<int64_t>(keys.root_keys.size());
  for (const auto& track : keys.rotation_keys) key_count += static_cast<int64_t>(track.size());
  if (Status s = limits.CheckKeys(key_count, ""); !s.ok()) {
    return reader.Error(top.Field("keys"), s.message());
  }
  Status valid = keys.Validate(out.skeleton);  // what the fields alone cannot say (loop seams)
  if (!valid.ok()) return reader.Error(top.Field("keys"), valid.message());
  out.keys = std::move(keys);
  return Status::Ok();
}

}  // namespace

Result<JsonClip> ParseJsonClip(std::string_view text, const std::string& label,
                               const SkeletonResolver& resolver, const WorkLimits& limits) {
  auto parsed = ParseJsonDocument(text, label);
  if (!parsed.ok()) return parsed.status();
  const json& root = *parsed;
  const DocumentReader reader(label);
  const Path top;
  MOTIONKB_RETURN_IF_ERROR(reader.CheckFormat(root, kJsonClipFormat));
  MOTIONKB_RETURN_IF_ERROR(reader.CheckObject(root, top,
                                              {"format", "version", "name", "group", "description",
                                               "tags", "fps", "skeleton", "frames", "keys"},
                                              {"format", "version", "name", "fps", "skeleton"}));
  const bool has_frames = root.contains("frames");
  const bool has_keys = root.contains("keys");
  if (has_frames == has_keys) {
    return reader.Error(top, has_frames ? "holds both frames and keys; give exactly one"
                                        : "holds neither frames (dense) nor keys (keyframes); "
                                          "give exactly one");
  }
  ClipFields fields;
  MOTIONKB_RETURN_IF_ERROR(ReadClipFields(reader, root, limits, fields));

  JsonClip out;
  out.source_file = FileName(label);
  out.content_hash = ContentHash(text);
  MOTIONKB_RETURN_IF_ERROR(ReadClipSkeleton(reader, root, resolver, out));
  if (Status s = limits.CheckJoints(out.skeleton.joint_count(), ""); !s.ok()) {
    return reader.Error(top.Field("skeleton"), s.message());
  }
  MOTIONKB_RETURN_IF_ERROR(has_frames ? ReadDenseClip(reader, root, fields, limits, out)
                                      : ReadKeyedClip(reader, root, fields, limits, out));
  return out;
}

Result<JsonClip> ReadJsonClipFile(const std::string& path, const SkeletonResolver& resolver,
                                  const WorkLimits& limits) {
  auto text = ReadFileBytes(path);
  if (!text.ok()) return text.status();
  return ParseJsonClip(*text, path, resolver, limits);
}

Result<Skeleton> ParseJsonSkeleton(std::string_view text, const std::string& label) {
  auto parsed = ParseJsonDocument(text, label);
  if (!parsed.ok()) return parsed.status();
  const DocumentReader reader(label);
  Skeleton skeleton;
  MOTIONKB_RETURN_IF_ERROR(reader.ReadSkeleton(*parsed, Path{}, true, &skeleton));
  if (skeleton.name.empty()) skeleton.name = FileName(label);
  return skeleton;
}

Result<Skeleton> ReadJsonSkeletonFile(const std::string& path) {
  auto text = ReadFileBytes(path);
  if (!text.ok()) return text.status();
  return ParseJsonSkeleton(*text, path);
}

bool IsJsonSkeletonDocument(std::string_view text) {
  const json root = json::parse(text.begin(), text.end(), nullptr, false);
  return root.is_object() && root.contains("format") && root["format"].is_string() &&
         root["format"].get<std::string>() == kJsonSkeletonFormat;
}

}  // namespace motionkb
