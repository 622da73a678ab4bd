#include "importers/gltf_extras.h"

#include <xxhash.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "base/angles.h"

namespace motionkb::gltf_extras {
namespace {

using Value = tinygltf::Value;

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

// A float as the double nearest its shortest decimal form: the JSON says 1.25, not
// 1.2500000476837158, and reads back as the same float.
double Short(float value) {
  char text[32];
  const auto written = std::to_chars(text, text + sizeof text, value);
  double out = value;
  std::from_chars(text, written.ptr, out);
  return out;
}

// Sets object[key] to a fact (an angle in degrees when `angle`); unmeasured facts are left out.
void PutFact(Value::Object& object, const char* key, float value, bool angle = false) {
  if (!std::isfinite(value)) return;
  object[key] =
      Number(Short(angle ? static_cast<float>(static_cast<double>(value) * kDegPerRad) : value));
}

float FactMember(const Value* object, const char* key, bool angle = false) {
  const std::optional<double> value = NumberMember(object, key);
  if (!value) return kNoFact;
  return static_cast<float>(angle ? *value / kDegPerRad : *value);
}

std::optional<int> IntMember(const Value* object, const char* key) {
  const std::optional<double> value = NumberMember(object, key);
  if (!value || *value != std::floor(*value) || std::abs(*value) > 2e9) return std::nullopt;
  return static_cast<int>(*value);
}

std::optional<Side> SideMember(const Value* object, const char* key) {
  const std::optional<std::string> text = StringMember(object, key);
  if (text == "left") return Side::kLeft;
  if (text == "right") return Side::kRight;
  return std::nullopt;
}

const char* SideName(Side side) { return side == Side::kLeft ? "left" : "right"; }

// The facts shared by a clip and its cycles: speed, stride, cadence, turn_rate_deg,
// travel_heading_deg, travel_direction_deg, vertical_range.
Value FactsValue(const MotionFacts& facts) {
  Value::Object out;
  PutFact(out, "speed", facts.speed);
  PutFact(out, "stride", facts.stride);
  PutFact(out, "cadence", facts.cadence);
  PutFact(out, "turn_rate_deg", facts.turn_rate, true);
  PutFact(out, "travel_heading_deg", facts.travel_heading, true);
  PutFact(out, "travel_direction_deg", facts.travel_direction, true);
  PutFact(out, "vertical_range", facts.vertical_range);
  return Object(std::move(out));
}

MotionFacts ReadFacts(const Value* object) {
  MotionFacts facts;
  if (object == nullptr || !object->IsObject()) return facts;
  facts.speed = FactMember(object, "speed");
  facts.stride = FactMember(object, "stride");
  facts.cadence = FactMember(object, "cadence");
  facts.turn_rate = FactMember(object, "turn_rate_deg", true);
  facts.travel_heading = FactMember(object, "travel_heading_deg", true);
  facts.travel_direction = FactMember(object, "travel_direction_deg", true);
  facts.vertical_range = FactMember(object, "vertical_range");
  return facts;
}

// A frame range as frames and as the times of their keys (float32 frame / fps, as the
// animation's input accessor holds them).
void PutFrames(Value::Object& object, int first, int last, double fps) {
  object["first_frame"] = Value(first);
  object["last_frame"] = Value(last);
  object["start_time"] = Number(Short(static_cast<float>(first / fps)));
  object["end_time"] = Number(Short(static_cast<float>(last / fps)));
}

Value AnalysisValue(const ClipAnalysis& a) {
  Value::Array contacts;
  contacts.reserve(a.contacts.size());
  for (const FootContact& contact : a.contacts) {
    Value::Object item{{"foot", Text(SideName(contact.foot))}, {"step", Value(contact.step)}};
    PutFrames(item, contact.first, contact.last, a.fps);
    contacts.push_back(Object(std::move(item)));
  }
  Value::Array cycles;
  cycles.reserve(a.cycles.size());
  for (const GaitCycle& cycle : a.cycles) {
    Value::Object item{{"foot", Text(SideName(cycle.foot))},
                       {"gait", Text(GaitClassName(cycle.gait))},
                       {"facts", FactsValue(cycle.facts)}};
    PutFrames(item, cycle.first, cycle.last, a.fps);
    cycles.push_back(Object(std::move(item)));
  }
  Value::Object out{{"version", Value(a.version)},
                    {"gait", Text(GaitClassName(a.gait))},
                    {"feet", Text(FeetSourceName(a.feet))},
                    {"note", Text(a.note)},
                    {"facts", FactsValue(a.facts)},
                    {"max_flight_seconds", Number(Short(a.max_flight_seconds))},
                    {"step_count", Value(a.step_count)}};
  // Left out when empty: tinygltf would write an empty array as null.
  if (!contacts.empty()) out["contacts"] = Value(std::move(contacts));
  if (!cycles.empty()) out["cycles"] = Value(std::move(cycles));
  PutFact(out, "leg_length", a.leg_length);
  PutFact(out, "ground_height", a.ground_height);
  PutFact(out, "speed_min", a.speed_min);
  PutFact(out, "speed_max", a.speed_max);
  PutFact(out, "facing_start_deg", a.facing_start, true);
  PutFact(out, "facing_end_deg", a.facing_end, true);
  PutFact(out, "turn_angle_deg", a.turn_angle, true);
  return Object(std::move(out));
}

// The frames of a contact or cycle; false when either is missing or they are out of order.
bool ReadFrames(const Value& item, int& first, int& last) {
  const std::optional<int> a = IntMember(&item, "first_frame");
  const std::optional<int> b = IntMember(&item, "last_frame");
  if (!a || !b || *a < 0 || *b < *a) return false;
  first = *a;
  last = *b;
  return true;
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
                             {"min_deg", Vec3(limits->min, kDegPerRad)},
                             {"max_deg", Vec3(limits->max, kDegPerRad)}});
  }
  if (ours.empty()) return Value();
  return Object({{kKey, Object(std::move(ours))}});
}

Value EndSiteExtras(int end_site) {
  return Object({{kKey, Object({{"end_site", Value(end_site)}})}});
}

Value AnimationExtras(const Clip& clip, const std::string& motion_hash,
                      const ClipAnalysis* analysis) {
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
  if (analysis != nullptr) ours["analysis"] = AnalysisValue(*analysis);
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

std::optional<ClipAnalysis> ReadAnimationAnalysis(const Value& extras) {
  const Value* ours = Ours(extras);
  const Value* in = ours != nullptr ? Member(*ours, "analysis") : nullptr;
  if (in == nullptr || !in->IsObject()) return std::nullopt;
  const std::optional<int> version = IntMember(in, "version");
  if (!version) return std::nullopt;
  ClipAnalysis a;
  a.version = *version;
  const ClipFacts clip = ReadAnimationExtras(extras);
  if (clip.fps) a.fps = *clip.fps;
  if (clip.frame_count) a.frame_count = static_cast<int>(*clip.frame_count);
  const std::optional<std::string> feet = StringMember(in, "feet");
  a.feet = feet == "names"      ? FeetSource::kNames
           : feet == "override" ? FeetSource::kOverride
                                : FeetSource::kNone;
  a.note = StringMember(in, "note").value_or("");
  auto gait_of = [](const Value* object) {
    auto gait = ParseGaitClass(StringMember(object, "gait").value_or(""));
    return gait.ok() ? *gait : GaitClass::kUnknown;
  };
  a.gait = gait_of(in);
  a.leg_length = FactMember(in, "leg_length");
  a.ground_height = FactMember(in, "ground_height");
  a.facts = ReadFacts(Member(*in, "facts"));
  a.speed_min = FactMember(in, "speed_min");
  a.speed_max = FactMember(in, "speed_max");
  a.facing_start = FactMember(in, "facing_start_deg", true);
  a.facing_end = FactMember(in, "facing_end_deg", true);
  a.turn_angle = FactMember(in, "turn_angle_deg", true);
  a.max_flight_seconds = std::max(0.0f, FactMember(in, "max_flight_seconds"));  // NaN -> 0
  a.step_count = std::max(0, IntMember(in, "step_count").value_or(0));
  if (const Value* contacts = Member(*in, "contacts"); contacts != nullptr && contacts->IsArray()) {
    for (size_t i = 0; i < contacts->ArrayLen(); ++i) {
      const Value& item = contacts->Get(static_cast<int>(i));
      FootContact contact;
      const std::optional<Side> foot = SideMember(&item, "foot");
      const Value* step = Member(item, "step");
      if (!foot || step == nullptr || !step->IsBool() ||
          !ReadFrames(item, contact.first, contact.last)) {
        continue;
      }
      contact.foot = *foot;
      contact.step = step->Get<bool>();
      a.contacts.push_back(contact);
    }
  }
  if (const Value* cycles = Member(*in, "cycles"); cycles != nullptr && cycles->IsArray()) {
    for (size_t i = 0; i < cycles->ArrayLen(); ++i) {
      const Value& item = cycles->Get(static_cast<int>(i));
      GaitCycle cycle;
      const std::optional<Side> foot = SideMember(&item, "foot");
      if (!foot || !ReadFrames(item, cycle.first, cycle.last)) continue;
      cycle.foot = *foot;
      cycle.gait = gait_of(&item);
      cycle.facts = ReadFacts(Member(item, "facts"));
      a.cycles.push_back(cycle);
    }
  }
  return a;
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
  auto min = Vec3Member(limits, "min_deg", 1.0 / kDegPerRad);
  auto max = Vec3Member(limits, "max_deg", 1.0 / kDegPerRad);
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
