#include "app/blend_poses.h"

#include <cmath>
#include <map>
#include <utility>

#include "app/clip_views.h"
#include "motion/retarget.h"

namespace motionkb {
namespace {

using nlohmann::json;

// `status`'s code with "<spelled setting>: <message>", naming the setting in `bad`.
Status Named(StatusCode code, const SettingSpelling& spell, const std::string& setting,
             const std::string& message, std::string* bad) {
  if (bad != nullptr) *bad = setting;
  return Status(code, spell(setting) + ": " + message);
}

// sources[i]'s clip read from `library`, carried onto `first`'s skeleton when that is another
// performer of its rig; the first clip (first == nullptr) as stored.
Result<StoredClip> LoadSource(Library& library, const std::string& name, const std::string& at,
                              const StoredClip* first, const SettingSpelling& spell,
                              std::string* bad) {
  auto loaded = LoadStoredClip(library, name);
  if (!loaded.ok()) {
    if (loaded.status().code() != StatusCode::kNotFound) return loaded.status();
    return Named(StatusCode::kNotFound, spell, at, loaded.status().message(), bad);
  }
  if (first == nullptr) return loaded;
  if (!first->skeleton.SameJoints(loaded->skeleton)) {
    return Named(StatusCode::kInvalidArgument, spell, at,
                 "clip '" + loaded->info.name + "' has a skeleton of other joints than '" +
                     first->info.name +
                     "' (joint names or parents differ; blended poses need the same joints)",
                 bad);
  }
  // Another performer of the same rig: the first clip's skeleton (offsets) wins.
  if (loaded->info.skeleton_id != first->info.skeleton_id) {
    auto carried = CarryClipOnto(loaded->clip, loaded->skeleton, first->skeleton);
    if (!carried.ok()) return carried.status();
    loaded->clip = std::move(carried).value();
    loaded->skeleton = first->skeleton;
  }
  return loaded;
}

}  // namespace

Status PoseBlendRequest::Validate(const SettingSpelling& spell, std::string* bad) const {
  if (sources.empty()) {
    if (bad != nullptr) *bad = "sources";
    return Status::InvalidArgument(spell("sources") + " holds no source");
  }
  for (size_t i = 0; i < sources.size(); ++i) {
    const std::string at = "sources[" + std::to_string(i) + "]";
    if (!std::isfinite(sources[i].time)) {
      if (bad != nullptr) *bad = at + ".time";
      return Status::InvalidArgument(spell(at + ".time") + " must be a finite number of seconds");
    }
    if (!(sources[i].weight >= 0.0) || !std::isfinite(sources[i].weight)) {
      if (bad != nullptr) *bad = at + ".weight";
      return Status::InvalidArgument(spell(at + ".weight") + " must be a finite number >= 0");
    }
  }
  return Status::Ok();
}

Result<PoseBlendOutcome> BlendStoredPoses(Library& library, const PoseBlendRequest& request,
                                          const SettingSpelling& spell, std::string* bad) {
  MOTIONKB_RETURN_IF_ERROR(request.Validate(spell, bad));
  const size_t n = request.sources.size();
  PoseBlendOutcome out;
  out.clip_of.resize(n);
  std::vector<float> weights(n);
  std::map<std::string, size_t> by_name;
  for (size_t i = 0; i < n; ++i) {
    const PoseSource& source = request.sources[i];
    out.times.push_back(source.time);
    weights[i] = static_cast<float>(source.weight);
    auto found = by_name.find(source.clip);
    if (found == by_name.end()) {
      const std::string at = "sources[" + std::to_string(i) + "].clip";
      auto loaded = LoadSource(library, source.clip, at,
                               out.clips.empty() ? nullptr : &out.clips.front(), spell, bad);
      if (!loaded.ok()) return loaded.status();
      found = by_name.emplace(source.clip, out.clips.size()).first;
      out.clips.push_back(std::move(loaded).value());
    }
    out.clip_of[i] = found->second;
  }
  double total = 0.0;
  for (const float w : weights) total += w;
  if (!(total > 0.0)) {
    return Named(StatusCode::kInvalidArgument, spell, "sources",
                 "the weights sum to 0; at least one must be positive", bad);
  }
  for (const float w : weights) out.weights.push_back(w / total);
  const Skeleton& skeleton = out.clips.front().skeleton;
  const size_t joints = skeleton.joints.size();
  std::vector<PoseBuffers> sampled;
  sampled.reserve(n);
  std::vector<PoseView> views;
  views.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const StoredClip& clip = out.clips[out.clip_of[i]];
    PoseBuffers& pose = sampled.emplace_back(joints);
    MOTIONKB_RETURN_IF_ERROR(
        SamplePose(clip.clip, clip.skeleton, out.times[i], request.wrap, pose.Span()));
    views.push_back(pose.View());
  }
  out.pose = PoseBuffers(joints);
  MOTIONKB_RETURN_IF_ERROR(BlendPoses(views, weights, {}, out.pose.Span()));
  if (request.world) ComputeWorld(skeleton, out.pose);
  return out;
}

json PoseBlendJson(const PoseBlendOutcome& o) {
  json used = json::array();
  for (size_t i = 0; i < o.clip_of.size(); ++i) {
    const StoredClip& clip = o.clips[o.clip_of[i]];
    used.push_back({{"clip_id", clip.info.id},
                    {"clip", clip.info.name},
                    {"time", o.times[i]},
                    {"weight", o.weights[i]}});
  }
  return {{"operation", "poses"},
          {"joints", JointNamesJson(o.clips.front().skeleton)},
          {"sources", std::move(used)},
          {"pose", PoseJson(o.pose)}};
}

}  // namespace motionkb
