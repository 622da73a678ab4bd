#include "importers/gltf_extras.h"

#include <xxhash.h>

#include <cmath>
#include <cstdio>

namespace motionkb::gltf_extras {
namespace {

using Value = tinygltf::Value;

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

Value Object(Value::Object object) { return Value(std::move(object)); }
Value Text(const std::string& text) { return Value(text); }
Value Number(double value) { return Value(value); }
Value Vec3(const glm::vec3& v, double factor) {
  return Value(Value::Array{Number(v.x * factor), Number(v.y * factor), Number(v.z * factor)});
}

const Value* Member(const Value& object, const char* key) {
  if (!object.IsObject() || !object.Has(key)) return nullptr;
  return &object.Get(key);
}
const Value* Ours(const Value& extras) { return Member(extras, kKey); }

std::optional<std::string> StringMember(const Value* object, const char* key) {
  if (object == nullptr) return std::nullopt;
  const Value* value = Member(*object, key);
  if (value == nullptr || !value->IsString()) return std::nullopt;
  return value->Get<std::string>();
}

std::optional<double> NumberMember(const Value* object, const char* key) {
  if (object == nullptr) return std::nullopt;
  const Value* value = Member(*object, key);
  if (value == nullptr || !value->IsNumber()) return std::nullopt;
  const double number = value->GetNumberAsDouble();
  if (!std::isfinite(number)) return std::nullopt;
  return number;
}

std::optional<glm::vec3> Vec3Member(const Value* object, const char* key, double factor) {
  if (object == nullptr) return std::nullopt;
  const Value* value = Member(*object, key);
  if (value == nullptr || !value->IsArray() || value->ArrayLen() != 3) return std::nullopt;
  glm::vec3 out;
  for (int a = 0; a < 3; ++a) {
    const Value& item = value->Get(a);
    if (!item.IsNumber() || !std::isfinite(item.GetNumberAsDouble())) return std::nullopt;
    out[a] = static_cast<float>(item.GetNumberAsDouble() * factor);
  }
  return out;
}

}  // namespace

Value AssetExtras() {
  return Object({{kKey, Object({{"format_version", Value(kFormatVersion)}})}});
}

Value JointExtras(const Skeleton& skeleton, int joint) {
  Value::Object ours;
  if (joint == 0) {
    ours["skeleton"] =
        Object({{"name", Text(skeleton.name)}, {"unit_scale", Number(skeleton.unit_scale)}});
  }
  if (const auto& limits = skeleton.joints[joint].limits) {
    ours["limits"] = Object({{"order", Text(std::string(EulerOrderName(limits->order)))},
                             {"min_deg", Vec3(limits->min, kDegreesPerRadian)},
                             {"max_deg", Vec3(limits->max, kDegreesPerRadian)}});
  }
  if (ours.empty()) return Value();
  return Object({{kKey, Object(std::move(ours))}});
}

Value EndSiteExtras(int end_site) {
  return Object({{kKey, Object({{"end_site", Value(end_site)}})}});
}

Value AnimationExtras(const Clip& clip, const std::string& motion_hash) {
  Value::Object tags;
  for (const auto& [key, value] : clip.tags) tags[key] = Text(value);
  Value::Object ours = {
      {"name", Text(clip.name)},
      {"group", Text(clip.group)},
      {"tags", Object(std::move(tags))},
      {"description", Text(clip.description)},
      {"source_file", Text(clip.source_file)},
      {"content_hash", Text(clip.content_hash)},
      {"motion_hash", Text(motion_hash)},
      {"frame_count", Value(clip.frame_count())},
  };
  return Object({{"fps", Number(clip.fps)}, {kKey, Object(std::move(ours))}});
}

ClipFacts ReadAnimationExtras(const Value& extras) {
  ClipFacts facts;
  if (auto fps = NumberMember(&extras, "fps"); fps && *fps > 0.0) facts.fps = *fps;
  const Value* ours = Ours(extras);
  if (ours == nullptr || !ours->IsObject()) return facts;
  facts.name = StringMember(ours, "name");
  facts.group = StringMember(ours, "group");
  facts.description = StringMember(ours, "description");
  facts.source_file = StringMember(ours, "source_file");
  facts.content_hash = StringMember(ours, "content_hash");
  facts.motion_hash = StringMember(ours, "motion_hash");
  if (auto count = NumberMember(ours, "frame_count"); count && *count >= 0 && *count < 1e15) {
    facts.frame_count = static_cast<int64_t>(*count);
  }
  if (const Value* tags = Member(*ours, "tags"); tags != nullptr && tags->IsObject()) {
    std::map<std::string, std::string> out;
    bool all_strings = true;
    for (const std::string& key : tags->Keys()) {
      const Value& value = tags->Get(key);
      if (!value.IsString()) {
        all_strings = false;
        break;
      }
      out[key] = value.Get<std::string>();
    }
    if (all_strings) facts.tags = std::move(out);
  }
  return facts;
}

SkeletonFacts ReadSkeletonExtras(const Value& extras) {
  SkeletonFacts facts;
  const Value* ours = Ours(extras);
  if (ours == nullptr) return facts;
  const Value* skeleton = Member(*ours, "skeleton");
  if (skeleton == nullptr || !skeleton->IsObject()) return facts;
  facts.name = StringMember(skeleton, "name");
  if (auto scale = NumberMember(skeleton, "unit_scale"); scale && *scale > 0.0) {
    facts.unit_scale = static_cast<float>(*scale);
  }
  return facts;
}

std::optional<JointLimits> ReadJointLimits(const Value& extras) {
  const Value* ours = Ours(extras);
  if (ours == nullptr) return std::nullopt;
  const Value* limits = Member(*ours, "limits");
  if (limits == nullptr || !limits->IsObject()) return std::nullopt;
  auto order_name = StringMember(limits, "order");
  if (!order_name) return std::nullopt;
  auto order = ParseEulerOrder(*order_name);
  auto min = Vec3Member(limits, "min_deg", 1.0 / kDegreesPerRadian);
  auto max = Vec3Member(limits, "max_deg", 1.0 / kDegreesPerRadian);
  if (!order || !min || !max) return std::nullopt;
  return JointLimits{*order, *min, *max};
}

std::optional<int> ReadEndSiteIndex(const Value& extras) {
  auto index = NumberMember(Ours(extras), "end_site");
  if (!index || *index < 0 || *index > 1e9 || *index != std::floor(*index)) return std::nullopt;
  return static_cast<int>(*index);
}

MotionHasher::MotionHasher() : state_(XXH3_createState()) {
  XXH3_128bits_reset(static_cast<XXH3_state_t*>(state_));
}

MotionHasher::~MotionHasher() { XXH3_freeState(static_cast<XXH3_state_t*>(state_)); }

void MotionHasher::Add(std::span<const float> values) {
  static_assert(sizeof(float) == 4);
  // x86-64 and AArch64 are little endian, as the hash's definition is.
  XXH3_128bits_update(static_cast<XXH3_state_t*>(state_), values.data(), values.size() * 4);
}

std::string MotionHasher::Finish() const {
  const XXH128_hash_t hash = XXH3_128bits_digest(static_cast<XXH3_state_t*>(state_));
  char hex[33];
  std::snprintf(hex, sizeof hex, "%016llx%016llx", static_cast<unsigned long long>(hash.high64),
                static_cast<unsigned long long>(hash.low64));
  return std::string("xxh3-128:") + hex;
}

}  // namespace motionkb::gltf_extras
