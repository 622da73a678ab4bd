// The service's route handlers. Each returns a Problem (nothing on success) and fills the
// response; the framework in api/service/server.cpp has already checked the query parameters, the
// caller's role and read the body where the route takes one.

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <tuple>

#include "api/service/server_internal.h"
#include "app/clip_operations.h"
#include "app/clip_output.h"
#include "app/json_views.h"
#include "app/library_export.h"
#include "app/library_import.h"
#include "base/content_hash.h"
#include "base/json_text.h"
#include "db/frame_blob.h"
#include "importers/bvh_reader.h"
#include "importers/gltf_reader.h"
#include "importers/json_clip.h"
#include "motion/euler.h"
#include "motion/forward_kinematics.h"
#include "motion/group_path.h"
#include "motion/joint_limits.h"
#include "motion/keyframe_clip.h"
#include "motion/names.h"
#include "motion/retarget.h"
#include "query/motion_quality.h"
#include "query/pose.h"
#include "query/search.h"
#include "query/synthesis.h"

namespace motionkb {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
double Degrees(double radians) { return radians * 180.0 / kPi; }
double Radians(double degrees) { return degrees * kPi / 180.0; }

// The response body, moved in (httplib 0.11's set_content copies it).
void SetBody(httplib::Response& res, std::string&& body, const char* type) {
  res.body = std::move(body);
  res.set_header("Content-Type", type);
}

void SendJson(httplib::Response& res, const json& body, int status = 200) {
  res.status = status;
  SetBody(res, JsonText(body), "application/json");
}

// The query parameter, or nullopt when absent.
using Query = std::multimap<std::string, std::string>;

std::optional<std::string> Param(const Query& query, const char* name) {
  auto it = query.find(name);
  if (it == query.end()) return std::nullopt;
  return it->second;
}

Problem IntParam(const Query& req, const char* name, int64_t min, int64_t max, int64_t& out) {
  const std::optional<std::string> text = Param(req, name);
  if (!text) return {};
  const std::string_view digits = *text;
  int64_t v = 0;
  auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec != std::errc() || ptr != digits.data() + digits.size()) {
    return BadRequest(
        "query parameter '" + std::string(name) + "': expected an integer, found '" + *text + "'",
        name);
  }
  if (v < min || v > max) {
    return BadRequest("query parameter '" + std::string(name) + "': " + *text +
                          " is out of range [" + std::to_string(min) + ", " + std::to_string(max) +
                          "]",
                      name);
  }
  out = v;
  return {};
}

Problem NumberParam(const Query& req, const char* name, double min, double max, double& out) {
  auto text = Param(req, name);
  if (!text) return {};
  char* end = nullptr;
  const double v = std::strtod(text->c_str(), &end);
  if (text->empty() || end != text->c_str() + text->size() || !std::isfinite(v)) {
    return BadRequest(
        "query parameter '" + std::string(name) + "': expected a number, found '" + *text + "'",
        name);
  }
  if (v < min || v > max) {
    return BadRequest("query parameter '" + std::string(name) + "': " + *text + " is out of range",
                      name);
  }
  out = v;
  return {};
}

Problem BoolParam(const Query& req, const char* name, bool& out) {
  auto text = Param(req, name);
  if (!text) return {};
  if (*text == "true" || *text == "1" || text->empty()) {
    out = true;
  } else if (*text == "false" || *text == "0") {
    out = false;
  } else {
    return BadRequest("query parameter '" + std::string(name) + "': expected true or false", name);
  }
  return {};
}

// tag=key or tag=key=value, repeatable.
Problem TagParams(const Query& req,
                  std::vector<std::pair<std::string, std::optional<std::string>>>& out) {
  auto range = req.equal_range("tag");
  for (auto it = range.first; it != range.second; ++it) {
    const std::string& text = it->second;
    const size_t eq = text.find('=');
    std::string key = text.substr(0, eq);
    if (key.empty()) return BadRequest("query parameter 'tag': '" + text + "' has no key", "tag");
    if (eq == std::string::npos) {
      out.emplace_back(std::move(key), std::nullopt);
    } else {
      out.emplace_back(std::move(key), text.substr(eq + 1));
    }
  }
  return {};
}

json ClipJson(const ClipInfo& info, int64_t revision) {
  json out = ClipSummaryJson(info);
  const std::string base = "/v1/clips/" + std::to_string(info.id);
  out["joint_count"] = info.joint_count;
  out["has_translations"] = info.has_translations;
  out["description"] = info.description;
  out["source_file"] = info.source_file;
  out["content_hash"] = info.content_hash;
  out["frames_bytes"] = info.frames_bytes;
  out["revision"] = revision;
  out["etag"] = ClipETag(info.id, revision);
  out["links"] = {{"self", base},
                  {"frames", base + "/frames"},
                  {"revisions", base + "/revisions"},
                  {"export", base + "/export"},
                  {"skeleton", "/v1/skeletons/" + std::to_string(info.skeleton_id)}};
  return out;
}

json SkeletonJson(const Skeleton& skeleton, int64_t clip_count) {
  json joints = json::array();
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    json limits = nullptr;
    if (joint.limits) {
      limits = {{"order", std::string(EulerOrderName(joint.limits->order))},
                {"min_deg",
                 {Degrees(joint.limits->min[0]), Degrees(joint.limits->min[1]),
                  Degrees(joint.limits->min[2])}},
                {"max_deg",
                 {Degrees(joint.limits->max[0]), Degrees(joint.limits->max[1]),
                  Degrees(joint.limits->max[2])}}};
    }
    joints.push_back({{"index", j},
                      {"name", joint.name},
                      {"parent", joint.parent},
                      {"offset", {joint.offset.x, joint.offset.y, joint.offset.z}},
                      {"limits", std::move(limits)}});
  }
  json sites = json::array();
  for (const EndSite& site : skeleton.end_sites) {
    sites.push_back(
        {{"parent", site.parent}, {"offset", {site.offset.x, site.offset.y, site.offset.z}}});
  }
  return {{"id", skeleton.id},
          {"name", skeleton.name},
          {"joint_count", skeleton.joint_count()},
          {"unit_scale", skeleton.unit_scale},
          {"clip_count", clip_count},
          {"joints", std::move(joints)},
          {"end_sites", std::move(sites)}};
}

std::optional<int64_t> ParseId(std::string_view text) {
  int64_t id = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc() || ptr != text.data() + text.size() || id <= 0) return std::nullopt;
  return id;
}

// The opaque paging cursor: base64url of "after:ID".
std::string EncodeCursor(int64_t after_id) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  const std::string text = "after:" + std::to_string(after_id);
  std::string out;
  uint32_t buffer = 0;
  int bits = 0;
  for (unsigned char c : text) {
    buffer = (buffer << 8) | c;
    bits += 8;
    while (bits >= 6) {
      bits -= 6;
      out += kAlphabet[(buffer >> bits) & 0x3f];
    }
  }
  if (bits > 0) out += kAlphabet[(buffer << (6 - bits)) & 0x3f];
  return out;
}

std::optional<int64_t> DecodeCursor(std::string_view cursor) {
  std::string text;
  uint32_t buffer = 0;
  int bits = 0;
  for (char c : cursor) {
    int v = -1;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    if (c >= '0' && c <= '9') v = c - '0' + 52;
    if (c == '-') v = 62;
    if (c == '_') v = 63;
    if (v < 0) return std::nullopt;
    buffer = (buffer << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      text += static_cast<char>((buffer >> bits) & 0xff);
    }
  }
  if (text.rfind("after:", 0) != 0) return std::nullopt;
  const std::string_view digits = std::string_view(text).substr(6);
  int64_t id = 0;
  auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
  if (ec != std::errc() || ptr != digits.data() + digits.size() || id < 0) return std::nullopt;
  return id;
}

// A file name as a client gave it, reduced to its last path segment; "" when unusable.
// The folder part of a client's file name ("walk/back" of "walk/back/01.bvh", '\\' read as '/'),
// for ?group_from_path; the group rules check its segments ("..", "." are refused there).
std::string ClientFolder(std::string_view name) {
  const size_t slash = name.find_last_of("/\\");
  if (slash == std::string_view::npos) return "";
  std::string folder(name.substr(0, slash));
  std::replace(folder.begin(), folder.end(), '\\', '/');
  while (!folder.empty() && folder.front() == '/') folder.erase(0, 1);
  return folder;
}

std::string SafeFileName(std::string_view name) {
  const size_t slash = name.find_last_of("/\\");
  std::string base(slash == std::string_view::npos ? name : name.substr(slash + 1));
  if (base == "." || base == ".." || base.size() > 255) return "";
  for (char c : base) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "";
  }
  return base;
}

// A private temporary folder removed with its contents on destruction.
class UploadDir {
 public:
  UploadDir() {
    std::string pattern = (fs::temp_directory_path() / "motionkb-upload-XXXXXX").string();
    if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~UploadDir() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  UploadDir(const UploadDir&) = delete;
  UploadDir& operator=(const UploadDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

Problem MotionParams(const Query& req, BvhImportOptions& bvh) {
  double scale = 0.0;
  if (Problem p = NumberParam(req, "scale", 1e-6, 1e6, scale)) return p;
  bvh.scale = static_cast<float>(scale);
  if (auto up = Param(req, "up")) {
    if (*up != "y" && *up != "z") return BadRequest("query parameter 'up': expected y or z", "up");
    bvh.up = *up == "z" ? UpAxis::kZ : UpAxis::kY;
  }
  return {};
}

// A motion body parsed into a skeleton and one clip; `keys` is set for a JSON clip in the
// keyframe form (then `clip` is unused: the library bakes the keys).
struct ParsedMotion {
  Skeleton skeleton;
  Clip clip;
  std::optional<KeyframeClip> keys;
  std::string file_name;  // as messages name the upload (?filename= or NAME.bvh)
};

// A JSON clip's skeleton reference resolved in `library`: "#12" or a stored skeleton's name.
// File references (docs/json-clip.md's second rule) are refused: the service reads no files.
Result<Skeleton> ResolveStoredSkeleton(Library& library, const std::string& reference) {
  if (reference.size() > 1 && reference[0] == '#') {
    const std::optional<int64_t> id = ParseId(std::string_view(reference).substr(1));
    if (!id) return Status::InvalidArgument("'" + reference + "' is not a skeleton id (#12)");
    auto skeleton = library.GetSkeleton(*id);
    if (!skeleton.ok() && skeleton.status().code() == StatusCode::kNotFound) {
      return Status::NotFound("no stored skeleton " + reference);
    }
    return skeleton;
  }
  const bool file_like =
      reference.find_first_of("/\\") != std::string::npos || reference.ends_with(".json");
  auto skeletons = library.ListSkeletons();
  if (!skeletons.ok()) return skeletons.status();
  std::vector<int64_t> named;
  for (const SkeletonInfo& info : *skeletons) {
    if (info.name == reference) named.push_back(info.id);
  }
  if (named.size() == 1) return library.GetSkeleton(named.front());
  if (named.empty()) {
    return Status::InvalidArgument(
        "'" + reference + "' is no stored skeleton's name" +
        (file_like ? " (the service reads no skeleton files: send the skeleton inline, or "
                     "refer to a stored one as \"#id\" or by name)"
                   : ""));
  }
  std::string ids;
  for (int64_t id : named) ids += (ids.empty() ? "#" : ", #") + std::to_string(id);
  return Status::FailedPrecondition(std::to_string(named.size()) + " stored skeletons (" + ids +
                                    ") are named '" + reference + "'; refer to one by its id");
}

// A .gltf body's buffers must be embedded (data: URIs): a service cannot fetch the files a
// buffer names beside the upload. GLB bytes, and JSON that does not parse (the glTF reader
// names its error), pass.
Problem CheckEmbeddedBuffers(std::string_view body, const std::string& file_name) {
  if (body.size() >= 4 && body.substr(0, 4) == "glTF") return {};
  const json document = json::parse(body, nullptr, false);
  if (!document.is_object() || !document.contains("buffers") || !document["buffers"].is_array()) {
    return {};
  }
  const json& buffers = document["buffers"];
  for (size_t i = 0; i < buffers.size(); ++i) {
    if (!buffers[i].is_object() || !buffers[i].contains("uri")) continue;  // GLB-style or bad
    const json& uri = buffers[i]["uri"];
    if (uri.is_string() && uri.get<std::string>().rfind("data:", 0) == 0) continue;
    const std::string field = "buffers[" + std::to_string(i) + "].uri";
    const std::string text = uri.is_string() ? uri.get<std::string>() : JsonText(uri);
    Problem p = BadRequest(file_name + ": " + field + " is the external file '" + text +
                               "'; the service cannot fetch files beside an upload (embed the "
                               "buffer as a data: URI, or send a GLB)",
                           field);
    p.extra["buffer"] = i;
    p.extra["uri"] = text;
    return p;
  }
  return {};
}

// The body of POST or PUT /v1/clips: a glTF file or a JSON clip (docs/json-clip.md, its
// skeleton reference resolved in `library`) by content type, else BVH (with ?scale= and ?up=),
// named by ?filename= or else by `stem` and its type's extension.
Problem ParseMotionBody(const Service::Impl::Call& call, const std::string& stem,
                        const WorkLimits& work, Library& library, ParsedMotion& out) {
  BvhImportOptions bvh;
  if (Problem p = MotionParams(call.query, bvh)) return p;
  const std::string media = MediaType(call.req.get_header_value("Content-Type"));
  const bool gltf = media == "model/gltf-binary" || media == "model/gltf+json";
  const bool json_clip = media == "application/json";
  std::string file_name = SafeFileName(Param(call.query, "filename").value_or(""));
  if (file_name.empty()) {
    file_name = stem + (media == "model/gltf-binary" ? ".glb"
                        : gltf                       ? ".gltf"
                        : json_clip                  ? ".json"
                                                     : ".bvh");
  }
  if (json_clip) {
    auto document = ParseJsonClip(
        call.body, file_name,
        [&](const std::string& reference) { return ResolveStoredSkeleton(library, reference); },
        work);
    if (!document.ok()) return FromStatus(document.status());
    out.skeleton = std::move(document->skeleton);
    if (document->keys) {
      out.keys = std::move(document->keys);
      out.clip.name = out.keys->name;
    } else {
      out.clip = std::move(*document->clip);
      out.clip.source_file = document->source_file;
      out.clip.content_hash = document->content_hash;
    }
  } else if (gltf) {
    if (Problem p = CheckEmbeddedBuffers(call.body, file_name)) return p;
    GltfImportOptions options;
    options.limits = work;
    auto motions = ParseGltf(call.body, file_name, "", options);
    if (!motions.ok()) return FromStatus(motions.status());
    if (motions->clips.size() != 1) {
      return BadRequest(file_name + ": holds " + std::to_string(motions->clips.size()) +
                        " animations; POST /v1/import stores files with several clips");
    }
    out.skeleton = std::move(motions->skeleton);
    out.clip = std::move(motions->clips.front());
    // (The glTF reader names the source itself: the original file, as the extras say, when
    // the motion is what motionkb wrote, else this one.)
  } else {
    BvhReader reader;
    bvh.limits = work;
    auto motion = reader.Parse(call.body, file_name, bvh);
    if (!motion.ok()) return FromStatus(motion.status());
    out.skeleton = std::move(motion->skeleton);
    out.clip = std::move(motion->clip);
    out.clip.content_hash = ContentHash(call.body);
    out.clip.source_file = file_name;
  }
  if (out.clip.name.empty()) out.clip.name = fs::path(file_name).stem().string();
  if (out.skeleton.name.empty()) out.skeleton.name = file_name;
  out.file_name = file_name;
  return {};
}

// ?limits=report|clamp|reject (default report), as `motionkb import --limits`.
Problem LimitsParam(const Query& query, LimitPolicy& out) {
  auto text = Param(query, "limits");
  if (!text) return {};
  auto policy = ParseLimitPolicy(*text);
  if (!policy.ok()) {
    return BadRequest("query parameter 'limits': " + policy.status().message(), "limits");
  }
  out = *policy;
  return {};
}

// The 422 for a clip that ?limits=reject refuses: the detail (ApplyLimitPolicy's) names the
// joint, frame, axis and angle; so do the members joint, frame, axis and angle_deg.
Problem LimitProblem(const Status& status, const Skeleton& skeleton, const LimitReport& report) {
  Problem p = MakeProblem(422, status.message() + "; nothing was stored");
  if (report.listed.empty()) return p;
  const LimitViolation& v = report.listed.front();
  if (v.joint >= 0 && v.joint < skeleton.joint_count()) {
    const Joint& joint = skeleton.joints[v.joint];
    p.extra["joint"] = joint.name;
    if (joint.limits && v.axis >= 0 && v.axis < 3) {
      p.extra["axis"] = std::string(1, "xyz"[EulerAxis(joint.limits->order, v.axis)]);
    }
  }
  p.extra["frame"] = v.frame;
  p.extra["angle_deg"] = Degrees(v.angle);
  p.extra["min_deg"] = Degrees(v.min);
  p.extra["max_deg"] = Degrees(v.max);
  p.extra["limit_violations"] = report.violations;
  return p;
}

// Applies `policy` to a POST or PUT /v1/clips motion against `stored` (the stored record of
// its skeleton: limits set there rule), as ImportMotionFiles does to each file's clips
// (app/library_import.cpp ApplyLimits): ApplyLimitPolicy on the frames (baked from the keys
// for a keyframe clip); clamp rewrites the frames, or clamps the keys (ClampKeysToLimits) so
// that the stored keys re-bake to the clamped frames. `out` gets the answer's "limits" member.
Problem ApplyClipLimits(LimitPolicy policy, const Skeleton& stored, ParsedMotion& motion,
                        json& out) {
  std::optional<Clip> baked;
  if (motion.keys) {
    auto frames = BakeKeyframeClip(*motion.keys, stored);
    if (!frames.ok()) return FromStatus(frames.status());
    baked = std::move(frames).value();
    baked->description = motion.keys->description;
    baked->source_file = motion.keys->source_file;
    baked->content_hash = motion.keys->content_hash;
  }
  const bool had_keys = motion.keys.has_value();
  Clip& clip = baked ? *baked : motion.clip;
  FileReport file;  // the import's report fields, so that the answer reads as the CLI's
  file.path = motion.file_name;
  LimitReport limits;
  Status applied = ApplyLimitsToClip(policy, stored, clip, motion.keys, file, &limits);
  if (!applied.ok()) return LimitProblem(applied, stored, limits);
  // Clamped keys that no longer bake: the clamped frames are stored without keys.
  if (had_keys && !motion.keys) motion.clip = std::move(*baked);
  if (std::string summary = LimitSummary(file, policy); !summary.empty()) {
    file.notes.insert(file.notes.begin(), std::move(summary));
  }
  out = {{"policy", LimitPolicyName(policy)},
         {"limit_violations", file.limit_violations},
         {"first_violation", file.first_violation},
         {"clamped", file.clamped},
         {"notes", file.notes}};
  return {};
}

// ?group=, normalised into `out`; `out` stays as it is when absent.
Problem GroupParam(const Query& query, std::string& out) {
  auto group = Param(query, "group");
  if (!group) return {};
  auto normalized = NormalizeGroupPath(*group);
  if (!normalized.ok()) {
    return BadRequest("query parameter 'group': " + normalized.status().message(), "group");
  }
  out = std::move(normalized).value();
  return {};
}

// The tag= parameters added to a tag map (a bare key gets the value "").
Problem TagMapParams(const Query& query, std::map<std::string, std::string>& out) {
  std::vector<std::pair<std::string, std::optional<std::string>>> tags;
  if (Problem p = TagParams(query, tags)) return p;
  for (auto& [key, value] : tags) out[key] = value.value_or("");
  return {};
}

// Answers 304 when If-None-Match lists `etag` (true: the handler is done); sets the ETag.
bool NotModified(Service::Impl::Call& call, const std::string& etag) {
  call.res.set_header("ETag", etag);
  if (!ETagListMatches(call.req.get_header_value("If-None-Match"), etag)) return false;
  call.res.status = 304;
  return true;
}

// 412, with the current ETag, unless `if_match` lists the clip's current ETag; `revision` gets
// the clip's current revision.
Problem CheckIfMatch(Library& library, const ClipInfo& info, const std::string& if_match,
                     httplib::Response& res, int64_t& revision) {
  auto current = library.CurrentRevision(info.id);
  if (!current.ok()) return FromStatus(current.status());
  revision = *current;
  const std::string etag = ClipETag(info.id, revision);
  if (ETagListMatches(if_match, etag)) return {};
  res.set_header("ETag", etag);
  Problem p =
      MakeProblem(412, "clip '" + info.name + "' is at revision " + std::to_string(revision) +
                           " (ETag " + etag + "); If-Match was " + if_match);
  p.extra["current_etag"] = etag;
  return p;
}

json FactValue(float value, bool angle = false) {
  if (std::isnan(value)) return nullptr;
  return angle ? Degrees(value) : static_cast<double>(value);
}

// Facts with angles in degrees (*_deg), unmeasured ones null.
json FactsJson(const MotionFacts& f) {
  return {{"speed", FactValue(f.speed)},
          {"stride", FactValue(f.stride)},
          {"cadence", FactValue(f.cadence)},
          {"turn_rate_deg", FactValue(f.turn_rate, true)},
          {"travel_heading_deg", FactValue(f.travel_heading, true)},
          {"travel_direction_deg", FactValue(f.travel_direction, true)},
          {"vertical_range", FactValue(f.vertical_range)}};
}

json AnalysisJson(const ClipAnalysis& a) {
  json segments = json::array();
  for (size_t i = 0; i < a.cycles.size(); ++i) {
    const GaitCycle& c = a.cycles[i];
    segments.push_back({{"index", i},
                        {"foot", c.foot == Side::kLeft ? "left" : "right"},
                        {"first_frame", c.first},
                        {"last_frame", c.last},
                        {"gait", GaitClassName(c.gait)},
                        {"facts", FactsJson(c.facts)}});
  }
  return {{"version", a.version},
          {"gait", GaitClassName(a.gait)},
          {"feet", FeetSourceName(a.feet)},
          {"note", a.note},
          {"leg_length", FactValue(a.leg_length)},
          {"facts", FactsJson(a.facts)},
          {"speed_min", FactValue(a.speed_min)},
          {"speed_max", FactValue(a.speed_max)},
          {"facing_start_deg", FactValue(a.facing_start, true)},
          {"facing_end_deg", FactValue(a.facing_end, true)},
          {"turn_angle_deg", FactValue(a.turn_angle, true)},
          {"step_count", a.step_count},
          {"contacts", a.contacts.size()},
          {"segments", std::move(segments)}};
}

// One fact of a search request: {"min", "max"} filter (an arc for angles), {"target",
// "weight"} ranking, or both. Angles come in degrees.
Problem ReadFactQuery(const json& body, const char* key, Fact fact, bool angle,
                      SearchQuery& query) {
  if (!body.contains(key)) return {};
  const json& v = body[key];
  if (Problem p = CheckObject(v, key, {"min", "max", "target", "weight"})) return p;
  const double limit = angle ? 3600.0 : 1e9;
  auto read = [&](const char* name, double& out) -> Problem {
    double value = 0.0;
    if (Problem p = ReadNumber(v[name], FieldPath(key, name), -limit, limit, value)) return p;
    out = angle ? Radians(value) : value;
    return {};
  };
  if (v.contains("min") || v.contains("max")) {
    FactRange range;
    if (v.contains("min")) {
      if (Problem p = read("min", range.lo)) return p;
    }
    if (v.contains("max")) {
      if (Problem p = read("max", range.hi)) return p;
    }
    if (!angle && range.lo > range.hi) {
      return BadRequest("field '" + std::string(key) + "': min is greater than max", key);
    }
    query.ranges[static_cast<int>(fact)] = range;
  }
  if (v.contains("target")) {
    FactTarget target;
    target.fact = fact;
    if (Problem p = read("target", target.value)) return p;
    if (v.contains("weight")) {
      if (Problem p = ReadNumber(v["weight"], FieldPath(key, "weight"), 0.0, 1e6, target.weight)) {
        return p;
      }
    }
    query.targets.push_back(target);
  } else if (v.contains("weight")) {
    return BadRequest("field '" + FieldPath(key, "weight") + "' needs a target",
                      FieldPath(key, "weight"));
  }
  return {};
}

// The strings of the array body[key] (none when absent), each at most `max_length` bytes,
// handed to take(text, field) with field naming the item ("tags[2]"); take may refuse one.
template <class Take>
Problem ReadStrings(const json& body, const char* key, size_t max_length, const char* expected,
                    Take take) {
  const auto it = body.find(key);
  if (it == body.end()) return {};
  if (!it->is_array())
    return BadRequest("field '" + std::string(key) + "': expected " + expected, key);
  for (size_t i = 0; i < it->size(); ++i) {
    std::string text;
    const std::string field = std::string(key) + "[" + std::to_string(i) + "]";
    if (Problem p = ReadString((*it)[i], field, max_length, text)) return p;
    if (Problem p = take(std::move(text), field)) return p;
  }
  return {};
}

Problem ReadTags(const json& body, const char* key, std::vector<TagFilter>& out) {
  return ReadStrings(body, key, 1024, "an array of \"key\" or \"key=value\"",
                     [&](const std::string& text, const std::string& field) -> Problem {
                       const size_t eq = text.find('=');
                       TagFilter tag;
                       tag.key = text.substr(0, eq);
                       if (eq != std::string::npos) tag.value = text.substr(eq + 1);
                       if (tag.key.empty()) {
                         return BadRequest("field '" + field + "': the tag has no key", field);
                       }
                       out.push_back(std::move(tag));
                       return {};
                     });
}

// The facts a search names: its request field, which fact, and whether it is an angle
// (degrees outside, radians inside). A hit's facts are FactsJson's (app/json_views.h).
struct FactField {
  const char* query;
  Fact fact;
  bool angle;
};
constexpr FactField kFactFields[] = {
    {"speed", Fact::kSpeed, false},
    {"stride", Fact::kStride, false},
    {"cadence", Fact::kCadence, false},
    {"turn_rate_deg", Fact::kTurnRate, true},
    {"heading_deg", Fact::kTravelHeading, true},
    {"travel_direction_deg", Fact::kTravelDirection, true},
    {"duration", Fact::kDuration, false},
};

// body[key] as a boolean into `out` (unchanged when absent).
Problem ReadBoolField(const json& body, const char* key, bool& out) {
  const auto it = body.find(key);
  if (it == body.end()) return {};
  if (!it->is_boolean()) {
    return BadRequest("field '" + std::string(key) + "': expected true or false", key);
  }
  out = it->get<bool>();
  return {};
}

// body["wrap"]: "clamp" (the default) or "loop".
Problem ReadWrap(const json& body, TimeWrap& out) {
  out = TimeWrap::kClamp;
  const auto it = body.find("wrap");
  if (it == body.end()) return {};
  std::string text;
  if (Problem p = ReadString(*it, "wrap", 16, text)) return p;
  if (text != "clamp" && text != "loop") {
    return BadRequest("field 'wrap': expected clamp or loop, found '" + text + "'", "wrap");
  }
  out = text == "loop" ? TimeWrap::kLoop : TimeWrap::kClamp;
  return {};
}

// A clip and its skeleton read from one snapshot, for sampling.
struct LoadedClip {
  ClipInfo info;
  Clip clip;
  Skeleton skeleton;
};

// The clip named by body field `field` (a name or #id), read with its skeleton.
Problem LoadClip(Library& library, const json& value, const std::string& field, LoadedClip& out) {
  std::string id;
  if (Problem p = ReadString(value, field, 1024, id)) return p;
  auto info = library.FindClip(id);
  if (!info.ok()) {
    Problem p = FromStatus(info.status());
    if (info.status().code() == StatusCode::kNotFound) {
      Problem missing = MakeProblem(404, "field '" + field + "': " + info.status().message());
      missing.extra["field"] = field;
      return missing;
    }
    return p;
  }
  auto clip = library.ReadClip(info->id);
  if (!clip.ok()) return FromStatus(clip.status());
  auto skeleton = library.GetSkeleton(info->skeleton_id);
  if (!skeleton.ok()) return FromStatus(skeleton.status());
  out.info = std::move(info).value();
  out.clip = std::move(clip).value();
  out.skeleton = std::move(skeleton).value();
  return {};
}

// Buffers for one pose of `joints` joints.
struct PoseBuffers {
  explicit PoseBuffers(size_t joints) : rotations(joints), translations(joints), world(joints) {}
  glm::vec3 root{0.0f};
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  std::vector<JointTransform> world;
  PoseSpan Span() { return {&root, rotations, translations}; }
};

// A pose as JSON: root_position, rotations [J][4] ([x, y, z, w]) and, with `world`, each
// joint's world position [J][3] (translations[0] must hold the root position).
json PoseJson(const Skeleton& skeleton, PoseBuffers& pose, bool world) {
  json rotations = json::array();
  for (const glm::quat& q : pose.rotations) rotations.push_back({q.x, q.y, q.z, q.w});
  json out = {{"root_position", {pose.root.x, pose.root.y, pose.root.z}},
              {"rotations", std::move(rotations)}};
  if (world) {
    std::vector<int> parents;
    parents.reserve(skeleton.joints.size());
    for (const Joint& joint : skeleton.joints) parents.push_back(joint.parent);
    LocalToWorld(parents, pose.rotations, pose.translations, pose.world);
    json positions = json::array();
    for (const JointTransform& t : pose.world) {
      positions.push_back({t.position.x, t.position.y, t.position.z});
    }
    out["world_positions"] = std::move(positions);
  }
  return out;
}

json JointNamesJson(const Skeleton& skeleton) {
  json names = json::array();
  for (const Joint& joint : skeleton.joints) names.push_back(joint.name);
  return names;
}

constexpr size_t kMaxSampleTimes = 10000;
constexpr size_t kMaxBlendSources = 64;
constexpr double kMaxSampleTime = 1e7;  // seconds, either sign

// ------------------------------------------------------------------ blend results

// Where POST /v1/blend stores the clip it made: the body's save_as {"name", "group", "tags"}.
struct SaveAs {
  std::string name;
  std::string group;
  std::map<std::string, std::string> tags;
};

// body.save_as into `out` (unset when absent); 400s name the field.
Problem ReadSaveAs(const json& body, std::optional<SaveAs>& out) {
  const auto it = body.find("save_as");
  if (it == body.end()) return {};
  const json& v = *it;
  if (Problem p = CheckObject(v, "save_as", {"name", "group", "tags"})) return p;
  SaveAs save;
  if (!v.contains("name")) {
    return BadRequest("field 'save_as.name': missing (it is required)", "save_as.name");
  }
  if (Problem p = ReadString(v["name"], "save_as.name", 512, save.name)) return p;
  if (save.name.empty())
    return BadRequest("field 'save_as.name': the name is empty", "save_as.name");
  if (save.name.front() == '#') {
    return BadRequest(
        "field 'save_as.name': '" + save.name + "' starts with '#', which names clips by id",
        "save_as.name");
  }
  for (const char c : save.name) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      return BadRequest("field 'save_as.name': the name has a control character", "save_as.name");
    }
  }
  if (v.contains("group")) {
    std::string text;
    if (Problem p = ReadString(v["group"], "save_as.group", 1024, text)) return p;
    auto group = NormalizeGroupPath(text);
    if (!group.ok()) {
      return BadRequest("field 'save_as.group': " + group.status().message(), "save_as.group");
    }
    save.group = std::move(group).value();
  }
  if (v.contains("tags")) {
    const json& tags = v["tags"];
    if (!tags.is_object()) {
      return BadRequest(
          "field 'save_as.tags': expected an object of strings, found " + JsonTypeName(tags),
          "save_as.tags");
    }
    for (const auto& [key, value] : tags.items()) {
      const std::string field = FieldPath("save_as.tags", key);
      bool bad_key = key.empty();
      for (const char c : key)
        bad_key = bad_key || c == '=' || static_cast<unsigned char>(c) <= 0x20;
      if (bad_key) {
        return BadRequest("field '" + field +
                              "': a tag key is not empty and has no '=', white space or control "
                              "characters",
                          key.empty() ? "save_as.tags" : field);
      }
      std::string text;
      if (Problem p = ReadString(value, field, 10000, text)) return p;
      save.tags[key] = std::move(text);
    }
  }
  out = std::move(save);
  return {};
}

// body.format: json (the default), bvh or glb.
Problem ReadClipFormat(const json& body, ExportFormat& out) {
  std::string name = "json";
  if (body.contains("format")) {
    if (Problem p = ReadString(body["format"], "format", 16, name)) return p;
  }
  const std::optional<ExportFormat> format = ParseExportFormat(name);
  if (!format || *format == ExportFormat::kGltf || *format == ExportFormat::kCsv) {
    return BadRequest("field 'format': expected json, bvh or glb, found '" + name + "'", "format");
  }
  out = *format;
  return {};
}

// A computed clip on its way out of POST /v1/blend.
struct MadeClip {
  const char* operation;     // "synth", "transition", "fit_steps"
  const Skeleton* skeleton;  // stored (id set)
  Clip clip;                 // named; its tags and description are kept when saved
  json facts;                // the operation's facts, answered with the clip
  std::map<std::string, std::string> file_headers;  // facts answered beside a BVH or GLB file
  const char* long_field;  // the field to name when the clip is too long for JSON
};

// A saved clip's 400 or 409 naming the save_as field the library refused.
Problem SaveProblem(const Status& status) {
  Problem p = FromStatus(status);
  const std::string& message = status.message();
  if (status.code() == StatusCode::kInvalidArgument && message.rfind("tag", 0) == 0) {
    return BadRequest("field 'save_as.tags': " + message, "save_as.tags");
  }
  if (status.code() == StatusCode::kInvalidArgument ||
      status.code() == StatusCode::kAlreadyExists) {
    p.detail = "field 'save_as.name': " + message;
    p.extra["field"] = "save_as.name";
  }
  return p;
}

// The caller may store clips (author or admin): 401 or 403 naming save_as otherwise.
Problem RequireAuthorForSave(const Service::Impl::Call& call) {
  if (call.who.role >= Role::kAuthor) return {};
  if (call.who.role == Role::kNone) {
    Problem p = MakeProblem(401,
                            "field 'save_as' stores a clip: it needs a bearer token with "
                            "role author or higher");
    p.extra["field"] = "save_as";
    return p;
  }
  Problem p =
      MakeProblem(403, "field 'save_as' stores a clip: token '" + call.who.name + "' has role " +
                           std::string(RoleName(call.who.role)) + "; storing needs author");
  p.extra["field"] = "save_as";
  p.extra["role"] = std::string(RoleName(call.who.role));
  p.extra["required_role"] = "author";
  return p;
}

// Answers a computed clip: stored under save_as (201, Location; the facts and the stored clip's
// record), else the facts with the clip as JSON, or the clip as a file in `format` with the
// file headers.
Problem AnswerMadeClip(Service::Impl& impl, Service::Impl::Call& call,
                       const std::optional<SaveAs>& save, ExportFormat format, MadeClip made) {
  json& facts = made.facts;
  facts["operation"] = made.operation;
  facts["frames"] = made.clip.frame_count();
  facts["fps"] = made.clip.fps;
  if (save) {
    for (const auto& [key, value] : save->tags) made.clip.tags[key] = value;
    std::unique_lock<std::timed_mutex> lock;
    if (Problem p = impl.LockWriter(lock, call.res)) return p;
    const ClipOutput output{.save_as = save->name, .group = save->group};
    auto id = WriteClipOutput(*impl.writer_, *made.skeleton, std::move(made.clip), output);
    if (!id.ok()) return SaveProblem(id.status());
    // The clip is committed from here on: the answer is a 201 whatever follows, so that a
    // client does not retry into a 409 for a save that happened.
    const Status reloaded = impl.ReloadIndex();
    auto info = impl.writer_->GetClipInfo(*id);
    lock.unlock();
    facts["clip_id"] = *id;
    if (info.ok()) facts["saved"] = ClipJson(*info, 1);
    if (!reloaded.ok()) {
      std::fprintf(stderr, "motionkb: clip #%lld saved, but the search index did not reload: %s\n",
                   static_cast<long long>(*id), reloaded.message().c_str());
    }
    call.res.set_header("Location", "/v1/clips/" + std::to_string(*id));
    call.res.set_header("ETag", ClipETag(*id, 1));
    SendJson(call.res, facts, 201);
    return {};
  }
  if (format == ExportFormat::kJson &&
      made.clip.frame_count() > impl.options_.limits.max_json_frames) {
    return BadRequest(
        "field '" + std::string(made.long_field) + "': the result has " +
            std::to_string(made.clip.frame_count()) + " frames; format json returns at most " +
            std::to_string(impl.options_.limits.max_json_frames) + " (ask for bvh or glb)",
        made.long_field);
  }
  ExportOptions export_options;
  export_options.format = format;
  std::string bytes;
  if (Status s = EncodeClips({{.skeleton = made.skeleton, .clips = {&made.clip}, .analyses = {}}},
                             export_options, bytes);
      !s.ok()) {
    return FromStatus(s);
  }
  if (format != ExportFormat::kJson) {
    call.res.set_header(
        "Content-Disposition",
        "attachment; filename=\"" + std::string(made.operation) + ExportExtension(format) + "\"");
    call.res.set_header("Motionkb-Frame-Count", std::to_string(made.clip.frame_count()));
    for (const auto& [name, value] : made.file_headers) call.res.set_header(name, value);
    SetBody(call.res, std::move(bytes),
            format == ExportFormat::kBvh ? "application/x-bvh" : "model/gltf-binary");
    return {};
  }
  json clip = json::parse(bytes, nullptr, false);
  if (clip.is_discarded()) return MakeProblem(500, "the computed clip did not encode as JSON");
  facts["clip"] = std::move(clip);
  SendJson(call.res, facts);
  return {};
}

// How the service names a setting in messages.
std::string FieldSpelling(std::string_view setting) {
  return "field '" + std::string(setting) + "'";
}

// body[key] {"clip", "frame"}: the clip loaded from `library` and the frame checked against it.
Problem ReadClipAtFrame(Library& library, const json& body, const char* key, LoadedClip& clip,
                        int& frame) {
  if (!body.contains(key)) {
    return BadRequest("field '" + std::string(key) + "': missing (it is required)", key);
  }
  const json& v = body[key];
  if (Problem p = CheckObject(v, key, {"clip", "frame"})) return p;
  for (const char* required : {"clip", "frame"}) {
    if (!v.contains(required)) {
      return BadRequest("field '" + FieldPath(key, required) + "': missing (it is required)",
                        FieldPath(key, required));
    }
  }
  const std::string frame_field = FieldPath(key, "frame");
  int64_t value = 0;
  if (Problem p = ReadInteger(v["frame"], frame_field, std::numeric_limits<int32_t>::min(),
                              std::numeric_limits<int32_t>::max(), value)) {
    return p;
  }
  if (Problem p = LoadClip(library, v["clip"], FieldPath(key, "clip"), clip)) return p;
  const int frames = clip.clip.frame_count();
  if (value < 0 || value >= frames) {
    Problem p =
        BadRequest("field '" + frame_field + "': frame " + std::to_string(value) +
                       " is outside clip '" + clip.info.name + "' (" + std::to_string(frames) +
                       " frames: 0.." + std::to_string(frames - 1) + ")",
                   frame_field);
    p.extra["frame"] = value;
    p.extra["frame_count"] = frames;
    return p;
  }
  frame = static_cast<int>(value);
  return {};
}

// POST /v1/blend operation transition: clip A up to a frame, then B from a frame
// (query/transition.h), as `motionkb transition` makes it.
Problem BlendTransition(Service::Impl& impl, Service::Impl::Call& call, const json& body) {
  if (Problem p = CheckObject(body, "",
                              {"operation", "from", "to", "method", "duration", "half_life",
                               "phase_align", "head_frames", "tail_frames", "format", "save_as"})) {
    return p;
  }
  std::optional<SaveAs> save;
  if (Problem p = ReadSaveAs(body, save)) return p;
  ExportFormat format = ExportFormat::kJson;
  if (Problem p = ReadClipFormat(body, format)) return p;
  TransitionSettings settings;
  if (body.contains("method")) {
    if (Problem p = ReadString(body["method"], "method", 32, settings.method)) return p;
  }
  for (const auto& [key, out] :
       {std::pair{"duration", &settings.duration}, std::pair{"half_life", &settings.half_life}}) {
    if (!body.contains(key)) continue;
    if (Problem p = ReadNumber(body[key], key, -60.0, 60.0, *out)) return p;
  }
  if (Problem p = ReadBoolField(body, "phase_align", settings.phase_align)) return p;
  const int64_t max_frames = impl.options_.limits.work.max_frames;
  for (const auto& [key, out] : {std::pair{"head_frames", &settings.head_frames},
                                 std::pair{"tail_frames", &settings.tail_frames}}) {
    if (!body.contains(key)) continue;
    int64_t value = 0;
    if (Problem p = ReadInteger(body[key], key, -1, max_frames, value)) return p;
    *out = static_cast<int>(value);
  }
  std::string bad;
  auto options = MakeTransitionOptions(settings, FieldSpelling, &bad);
  if (!options.ok()) return BadRequest(options.status().message(), bad);

  LoadedClip a, b;
  int frame_a = 0, frame_b = 0;
  {
    Service::Impl::Snapshot snapshot;
    if (Problem p = impl.ReadSnapshot(snapshot)) return p;
    if (Problem p = ReadClipAtFrame(*snapshot, body, "from", a, frame_a)) return p;
    if (Problem p = ReadClipAtFrame(*snapshot, body, "to", b, frame_b)) return p;
  }
  if (!a.skeleton.SameJoints(b.skeleton)) {
    return BadRequest("field 'to.clip': clips '" + a.info.name + "' and '" + b.info.name +
                          "' animate different skeletons (#" + std::to_string(a.info.skeleton_id) +
                          " and #" + std::to_string(b.info.skeleton_id) +
                          ") whose joint names or parents differ; a transition needs the same "
                          "joints",
                      "to.clip");
  }
  TransitionInfo info;
  auto clip =
      TransitionAcross(a.clip, frame_a, a.skeleton, b.clip, frame_b, b.skeleton, *options, &info);
  if (!clip.ok()) return FromStatus(clip.status());
  auto quality = MeasureMotionQuality(a.skeleton, *clip);
  if (!quality.ok()) return FromStatus(quality.status());
  json facts = TransitionFactsJson(*options, info, clip->frame_count());
  MadeClip made{.operation = "transition",
                .skeleton = &a.skeleton,
                .clip = std::move(clip).value(),
                .facts = std::move(facts),
                .file_headers = {},
                .long_field = "tail_frames"};
  made.clip.description = "transition: " + a.info.name + "@" + std::to_string(frame_a) + " -> " +
                          b.info.name + "@" + std::to_string(frame_b) + " by " +
                          TransitionMethodName(options->method);
  made.facts["from"] = {{"clip", a.info.name}, {"clip_id", a.info.id}, {"frame", frame_a}};
  made.facts["to"] = {{"clip", b.info.name}, {"clip_id", b.info.id}, {"frame", frame_b}};
  made.facts["quality"] = MotionQualityJson(a.skeleton, *quality);
  made.file_headers["Motionkb-Switch-Frame"] = std::to_string(info.switch_frame);
  made.file_headers["Motionkb-Transition-Frames"] = std::to_string(info.transition_frames);
  return AnswerMadeClip(impl, call, save, format, std::move(made));
}

// body.search for fit_steps: the gait cycle nearest a speed among those of the types, tags and
// gait named; its clip and cycle number into `clip_id` and `cycle`.
Problem FindCycle(const ClipIndex& index, const json& body, int64_t& clip_id, int& cycle) {
  const json& v = body["search"];
  if (Problem p = CheckObject(v, "search", {"types", "tags", "gait", "speed"})) return p;
  SearchQuery query;
  query.level = SearchLevel::kSegments;
  query.limit = 1;
  if (Problem p = ReadStrings(v, "types", 1024, "an array of group paths",
                              [&](const std::string& text, const std::string& field) -> Problem {
                                auto normalized = NormalizeGroupPath(text);
                                if (!normalized.ok()) {
                                  return BadRequest("field 'search." + field +
                                                        "': " + normalized.status().message(),
                                                    "search." + field);
                                }
                                query.types.push_back(std::move(normalized).value());
                                return {};
                              })) {
    return p;
  }
  if (Problem p = ReadTags(v, "tags", query.with_tags)) {
    p.detail = "field 'search." + p.detail.substr(std::strlen("field '"));
    p.extra["field"] = "search." + p.extra.value("field", std::string("tags"));
    return p;
  }
  if (v.contains("gait")) {
    std::string text;
    if (Problem p = ReadString(v["gait"], "search.gait", 64, text)) return p;
    auto gait = ParseGaitClass(text);
    if (!gait.ok() || (*gait != GaitClass::kWalk && *gait != GaitClass::kRun)) {
      return BadRequest("field 'search.gait': expected walk or run, found '" + text + "'",
                        "search.gait");
    }
    query.gaits = {*gait};
  } else {
    query.gaits = {GaitClass::kWalk, GaitClass::kRun};
  }
  if (!v.contains("speed")) {
    return BadRequest("field 'search.speed': missing (it is required)", "search.speed");
  }
  FactTarget target;
  target.fact = Fact::kSpeed;
  if (Problem p = ReadNumber(v["speed"], "search.speed", 1e-3, 100.0, target.value)) return p;
  query.targets.push_back(target);
  if (Status s = ValidateQuery(query); !s.ok()) return FromStatus(s);
  auto found = Search(index, query);
  if (!found.ok()) return FromStatus(found.status());
  if (found->hits.empty()) {
    Problem p = MakeProblem(422, "field 'search': no stored walk or run cycle matches");
    p.extra["field"] = "search";
    return p;
  }
  clip_id = found->hits.front().clip_id;
  cycle = found->hits.front().segment;
  return {};
}

// POST /v1/blend operation fit_steps: a clip's gait over a distance in whole steps
// (query/step_control.h), as `motionkb fit-steps` makes it.
Problem BlendFitSteps(Service::Impl& impl, Service::Impl::Call& call, const json& body) {
  if (Problem p =
          CheckObject(body, "",
                      {"operation", "clip", "search", "cycle", "distance", "steps", "min_step",
                       "max_step", "time", "min_cadence", "max_cadence", "hold_seconds", "format",
                       "save_as", "from_standing", "to_standing"})) {
    return p;
  }
  std::optional<SaveAs> save;
  if (Problem p = ReadSaveAs(body, save)) return p;
  ExportFormat format = ExportFormat::kJson;
  if (Problem p = ReadClipFormat(body, format)) return p;
  const bool by_clip = body.contains("clip"), by_search = body.contains("search");
  if (by_clip == by_search) {
    return BadRequest(by_clip ? "fields 'clip' and 'search': give one of them, not both"
                              : "field 'clip': missing (give a clip, or a search for a cycle)",
                      by_clip ? "search" : "clip");
  }
  if (by_search && body.contains("cycle")) {
    return BadRequest("field 'cycle': applies to a clip; a search picks the cycle", "cycle");
  }
  FitStepsSettings settings;
  if (!body.contains("distance")) {
    return BadRequest("field 'distance': missing (it is required)", "distance");
  }
  if (Problem p = ReadNumber(body["distance"], "distance", -1e3, 1e3, settings.distance)) return p;
  for (const auto& [key, out] :
       {std::pair{"steps", &settings.steps}, std::pair{"cycle", &settings.cycle}}) {
    if (!body.contains(key)) continue;
    int64_t value = 0;
    if (Problem p = ReadInteger(body[key], key, -1, 100000, value)) return p;
    *out = static_cast<int>(value);
  }
  for (const auto& [key, out] :
       {std::pair{"min_step", &settings.min_step}, std::pair{"max_step", &settings.max_step},
        std::pair{"hold_seconds", &settings.hold_seconds}}) {
    if (!body.contains(key)) continue;
    if (Problem p = ReadNumber(body[key], key, -100.0, 100.0, *out)) return p;
  }
  // Times and cadences: an hour, and steps per minute up to a sprint's several times.
  for (const auto& [key, out, most] : {std::tuple{"time", &settings.time, 3600.0},
                                       std::tuple{"min_cadence", &settings.min_cadence, 1000.0},
                                       std::tuple{"max_cadence", &settings.max_cadence, 1000.0}}) {
    if (!body.contains(key)) continue;
    if (Problem p = ReadNumber(body[key], key, -most, most, *out)) return p;
  }
  if (body.contains("cycle") && settings.cycle < 0) {
    return BadRequest("field 'cycle': must be a gait cycle's number >= 0", "cycle");
  }
  if (Problem p = ReadBoolField(body, "from_standing", settings.from_standing)) return p;
  if (Problem p = ReadBoolField(body, "to_standing", settings.to_standing)) return p;
  const std::shared_ptr<const ClipIndex> index = impl.Index();
  std::optional<FitStepsOutcome> outcome;
  {
    Service::Impl::Snapshot snapshot;
    if (Problem p = impl.ReadSnapshot(snapshot)) return p;
    json clip_field = by_clip ? body["clip"] : json();
    if (by_search) {
      int64_t clip_id = 0;
      if (Problem p = FindCycle(*index, body, clip_id, settings.cycle)) return p;
      clip_field = "#" + std::to_string(clip_id);
    }
    std::string id;
    if (Problem p = ReadString(clip_field, "clip", 1024, id)) return p;
    auto info = snapshot->FindClip(id);
    if (!info.ok()) {
      if (info.status().code() == StatusCode::kNotFound) {
        Problem p = MakeProblem(404, "field 'clip': " + info.status().message());
        p.extra["field"] = "clip";
        return p;
      }
      return FromStatus(info.status());
    }
    std::string bad;
    auto fitted = FitStepsOfClip(*snapshot, *index, *info, settings, FieldSpelling, &bad);
    if (!fitted.ok()) {
      const Status& s = fitted.status();
      if (s.code() == StatusCode::kFailedPrecondition) {
        return BadRequest("field 'clip': " + s.message(), "clip");
      }
      if (s.code() == StatusCode::kInvalidArgument && !bad.empty()) {
        return BadRequest(s.message().rfind("field '", 0) == 0
                              ? s.message()
                              : "field '" + bad + "': " + s.message(),
                          bad);
      }
      return FromStatus(s);
    }
    outcome = std::move(fitted).value();
  }
  FitStepsOutcome& o = *outcome;
  json facts = FitStepsFactsJson(o);
  facts.erase("clip");  // "clip" is the result; the source clip and cycle go in "source"
  facts.erase("cycle");
  facts["source"] = {{"clip", o.info.name}, {"clip_id", o.info.id}, {"cycle", o.cycle}};
  facts["end_error"] = facts["end_error_cm"].is_number()
                           ? json(facts["end_error_cm"].get<double>() / 100.0)
                           : json(nullptr);
  MadeClip made{
      .operation = "fit_steps",
      .skeleton = &o.skeleton,
      .clip = std::move(o.result.clip),
      .facts = std::move(facts),
      .file_headers = {{"Motionkb-Steps", std::to_string(o.result.steps)},
                       {"Motionkb-End-Error-Cm", JsonText(json(100.0 * o.result.end_error))}},
      .long_field = "distance"};
  return AnswerMadeClip(impl, call, save, format, std::move(made));
}

}  // namespace

// ------------------------------------------------------------------ the route table

std::vector<Service::Impl::Route> Service::Impl::MakeRoutes() {
  using I = Service::Impl;
  const std::vector<std::string> none;
  return {
      {"GET", "/v1/health", Role::kNone, Body::kNone, none, &I::Health, {}, {}},
      {"GET", "/v1/openapi.json", Role::kNone, Body::kNone, none, &I::OpenApi, {}, {}},
      {"GET", "/v1/stats", Role::kReader, Body::kNone, none, &I::Stats, {}, {}},
      {"GET", "/v1/groups", Role::kReader, Body::kNone, none, &I::ListGroups, {}, {}},
      {"GET", "/v1/groups/{path}", Role::kReader, Body::kNone, none, &I::GetGroup, {}, {}},
      {"PUT", "/v1/groups/{path}", Role::kAdmin, Body::kJsonOptional, none, &I::PutGroup, {}, {}},
      {"DELETE", "/v1/groups/{path}", Role::kAdmin, Body::kNone, none, &I::DeleteGroup, {}, {}},
      {"GET", "/v1/skeletons", Role::kReader, Body::kNone, none, &I::ListSkeletons, {}, {}},
      {"GET", "/v1/skeletons/{id}", Role::kReader, Body::kNone, none, &I::GetSkeleton, {}, {}},
      {"PATCH", "/v1/skeletons/{id}", Role::kAdmin, Body::kJson, none, &I::PatchSkeleton, {}, {}},
      {"PUT", "/v1/skeletons/{id}/limits", Role::kAdmin, Body::kJson, none, &I::PutLimits, {}, {}},
      {"GET",
       "/v1/clips",
       Role::kReader,
       Body::kNone,
       {"group", "tag", "q", "limit", "cursor"},
       &I::ListClips,
       {},
       {}},
      {"POST",
       "/v1/clips",
       Role::kAuthor,
       Body::kMotion,
       {"name", "group", "tag", "description", "filename", "scale", "up", "limits"},
       &I::PostClip,
       {},
       {}},
      {"GET", "/v1/clips/{id}", Role::kReader, Body::kNone, none, &I::GetClip, {}, {}},
      {"PUT",
       "/v1/clips/{id}",
       Role::kAuthor,
       Body::kMotion,
       {"filename", "scale", "up", "limits"},
       &I::PutClip,
       {},
       {}},
      {"DELETE", "/v1/clips/{id}", Role::kAdmin, Body::kNone, none, &I::DeleteClip, {}, {}},
      {"GET",
       "/v1/clips/{id}/frames",
       Role::kReader,
       Body::kNone,
       {"from", "to", "format"},
       &I::GetFrames,
       {},
       {}},
      {"GET",
       "/v1/clips/{id}/revisions",
       Role::kReader,
       Body::kNone,
       none,
       &I::ListRevisions,
       {},
       {}},
      {"GET",
       "/v1/clips/{id}/export",
       Role::kReader,
       Body::kNone,
       {"format", "rotation_order", "scale"},
       &I::ExportClip,
       {},
       {}},
      {"POST", "/v1/search", Role::kReader, Body::kJson, none, &I::SearchClips, {}, {}},
      {"POST", "/v1/sample", Role::kReader, Body::kJson, none, &I::SamplePoses, {}, {}},
      {"POST", "/v1/blend", Role::kReader, Body::kJson, none, &I::Blend, {}, {}},
      {"POST",
       "/v1/import",
       Role::kAdmin,
       Body::kImport,
       {"group", "pattern", "tag", "scale", "up", "replace", "stop_on_error", "filename", "limits",
        "name", "prefix", "group_from_path"},
       &I::Import,
       {},
       {}},
  };
}

// ------------------------------------------------------------------ service facts

Problem Service::Impl::Health(Call& call) {  // NOLINT(readability-make-member-function-const)
  SendJson(call.res,
           {{"status", "ok"},
            {"service", "motionkb"},
            {"schema_version", writer_->schema_version()},
            {"uptime_seconds",
             std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()}});
  return {};
}

Problem Service::Impl::OpenApi(Call& call) {
  SetBody(call.res, std::string(OpenApiDocument()), "application/json");
  return {};
}

Problem Service::Impl::Stats(Call& call) {
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto counts = snapshot->Counts();
  if (!counts.ok()) return FromStatus(counts.status());
  std::error_code ec;
  const auto file_bytes = fs::file_size(options_.library, ec);
  const auto wal_bytes = fs::file_size(options_.library + "-wal", ec);
  json by_route = json::object();
  uint64_t total = 0;
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    for (const auto& [label, statuses] : counts_) {
      json entry = json::object();
      for (const auto& [status, n] : statuses) entry[std::to_string(status)] = n;
      by_route[label] = std::move(entry);
    }
    total = requests_total_;
  }
  SendJson(
      call.res,
      {{"uptime_seconds",
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()},
       {"started_at",
        [&] {
          const auto t = std::chrono::system_clock::to_time_t(started_wall_);
          char text[32];
          std::tm tm{};
          gmtime_r(&t, &tm);
          std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
          return std::string(text);
        }()},
       {"library",
        {{"path", options_.library},
         {"bytes", ec ? 0 : file_bytes},
         {"wal_bytes", fs::exists(options_.library + "-wal") ? wal_bytes : 0},
         {"schema_version", writer_->schema_version()},
         {"clips", counts->clips},
         {"groups", counts->groups},
         {"skeletons", counts->skeletons},
         {"frames", counts->frames},
         {"frame_bytes", counts->frame_bytes}}},
       {"requests", {{"total", total}, {"in_flight", in_flight_.load()}, {"by_route", by_route}}}});
  return {};
}

// ------------------------------------------------------------------ groups

Problem Service::Impl::ListGroups(Call& call) {
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto tree = snapshot->GroupTree("");
  if (!tree.ok()) return FromStatus(tree.status());
  SendJson(call.res, GroupJson(*tree));
  return {};
}

Problem Service::Impl::GetGroup(Call& call) {
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto tree = snapshot->GroupTree(call.params[0]);
  if (!tree.ok()) return FromStatus(tree.status());
  SendJson(call.res, GroupJson(*tree));
  return {};
}

Problem Service::Impl::PutGroup(Call& call) {
  auto path = NormalizeGroupPath(call.params[0]);
  if (!path.ok()) return FromStatus(path.status());
  if (path->empty()) return BadRequest("the top-level group always exists", "path");
  std::optional<std::string> description;
  if (!call.body.empty()) {
    Problem problem;
    auto body = ParseJsonBody(call.body, problem);
    if (!body) return problem;
    if (Problem p = CheckObject(*body, "", {"description"})) return p;
    if (body->contains("description")) {
      std::string text;
      if (Problem p = ReadString((*body)["description"], "description", 10000, text)) return p;
      description = std::move(text);
    }
  }
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  auto transaction = writer_->BeginTransaction();
  if (!transaction.ok()) return FromStatus(transaction.status());
  auto before = writer_->GroupTree(*path);
  const bool existed = before.ok();
  if (!existed && before.status().code() != StatusCode::kNotFound) {
    return FromStatus(before.status());
  }
  if (Status s = writer_->CreateGroup(*path); !s.ok()) return FromStatus(s);
  if (description) {
    if (Status s = writer_->SetGroupDescription(*path, *description); !s.ok()) return FromStatus(s);
  }
  auto tree = writer_->GroupTree(*path);
  if (!tree.ok()) return FromStatus(tree.status());
  if (Problem p = CommitAndReload(*transaction)) return p;
  if (!existed) call.res.set_header("Location", "/v1/groups/" + *path);
  SendJson(call.res, GroupJson(*tree), existed ? 200 : 201);
  return {};
}

Problem Service::Impl::DeleteGroup(Call& call) {
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  if (Status s = writer_->RemoveGroup(call.params[0]); !s.ok()) return FromStatus(s);
  if (Status s = ReloadIndex(); !s.ok()) return FromStatus(s);
  call.res.status = 204;
  return {};
}

// ------------------------------------------------------------------ skeletons

Problem Service::Impl::ListSkeletons(Call& call) {
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto list = snapshot->ListSkeletons();
  if (!list.ok()) return FromStatus(list.status());
  json out = json::array();
  for (const SkeletonInfo& info : *list) {
    out.push_back({{"id", info.id},
                   {"name", info.name},
                   {"joint_count", info.joint_count},
                   {"unit_scale", info.unit_scale},
                   {"clip_count", info.clip_count},
                   {"links", {{"self", "/v1/skeletons/" + std::to_string(info.id)}}}});
  }
  SendJson(call.res, {{"skeletons", std::move(out)}});
  return {};
}

Problem Service::Impl::GetSkeleton(Call& call) {
  auto id = ParseId(call.params[0]);
  if (!id) return MakeProblem(404, "skeleton '" + call.params[0] + "' does not exist");
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto skeleton = snapshot->GetSkeleton(*id);
  if (!skeleton.ok()) return FromStatus(skeleton.status());
  int64_t clip_count = 0;
  auto list = snapshot->ListSkeletons();
  if (!list.ok()) return FromStatus(list.status());
  for (const SkeletonInfo& info : *list) {
    if (info.id == *id) clip_count = info.clip_count;
  }
  SendJson(call.res, SkeletonJson(*skeleton, clip_count));
  return {};
}

// {"name": "..."}: renames the skeleton (Library::RenameSkeleton: the name rule, and no other
// skeleton of that name, else 409).
Problem Service::Impl::PatchSkeleton(Call& call) {
  auto id = ParseId(call.params[0]);
  if (!id) return MakeProblem(404, "skeleton '" + call.params[0] + "' does not exist");
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  if (Problem p = CheckObject(*body, "", {"name"})) return p;
  if (!body->contains("name")) return BadRequest("field 'name' is required", "name");
  std::string name;
  if (Problem p = ReadString((*body)["name"], "name", kMaxNameBytes * 4, name)) return p;
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  if (Status s = writer_->RenameSkeleton(*id, name); !s.ok()) {
    Problem p = FromStatus(s);
    if (s.code() == StatusCode::kInvalidArgument) p.extra["field"] = "name";
    return p;
  }
  auto after = writer_->GetSkeleton(*id);
  if (!after.ok()) return FromStatus(after.status());
  auto list = writer_->ListSkeletons();
  if (!list.ok()) return FromStatus(list.status());
  int64_t clip_count = 0;
  for (const SkeletonInfo& info : *list) {
    if (info.id == *id) clip_count = info.clip_count;
  }
  SendJson(call.res, SkeletonJson(*after, clip_count));
  return {};
}

Problem Service::Impl::PutLimits(Call& call) {
  auto id = ParseId(call.params[0]);
  if (!id) return MakeProblem(404, "skeleton '" + call.params[0] + "' does not exist");
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  if (Problem p = CheckObject(*body, "", {"joints"})) return p;
  if (!body->contains("joints")) return BadRequest("field 'joints' is required", "joints");
  const json& joints = (*body)["joints"];
  if (Problem p = CheckObject(joints, "joints", {})) {
    if (!joints.is_object()) return p;  // unknown names are checked against the skeleton below
  }
  std::map<std::string, std::optional<JointLimits>> limits;
  for (const auto& [name, value] : joints.items()) {
    const std::string where = FieldPath("joints", name);
    if (value.is_null()) {
      limits[name] = std::nullopt;
      continue;
    }
    if (Problem p = CheckObject(value, where, {"order", "min_deg", "max_deg"})) return p;
    JointLimits limit;
    std::string order = "ZXY";
    if (value.contains("order")) {
      if (Problem p = ReadString(value["order"], FieldPath(where, "order"), 3, order)) return p;
    }
    auto parsed = ParseEulerOrder(order);
    if (!parsed) {
      return BadRequest("field '" + FieldPath(where, "order") + "': '" + order +
                            "' is not an Euler order (XYZ, XZY, YXZ, YZX, ZXY, ZYX)",
                        FieldPath(where, "order"));
    }
    limit.order = *parsed;
    for (const char* key : {"min_deg", "max_deg"}) {
      const std::string field = FieldPath(where, key);
      if (!value.contains(key)) return BadRequest("field '" + field + "' is required", field);
      const json& angles = value[key];
      if (!angles.is_array() || angles.size() != 3) {
        return BadRequest("field '" + field + "': expected an array of 3 angles in degrees", field);
      }
      for (int a = 0; a < 3; ++a) {
        double deg = 0.0;
        const std::string item = field + "[" + std::to_string(a) + "]";
        if (Problem p = ReadNumber(angles[a], item, -360.0, 360.0, deg)) return p;
        (std::strcmp(key, "min_deg") == 0 ? limit.min : limit.max)[a] =
            static_cast<float>(Radians(deg));
      }
    }
    for (int a = 0; a < 3; ++a) {
      if (limit.min[a] > limit.max[a]) {
        Problem p = BadRequest("joint '" + name + "': min_deg[" + std::to_string(a) +
                                   "] is greater than max_deg[" + std::to_string(a) + "]",
                               where);
        p.extra["joint"] = name;
        return p;
      }
    }
    limits[name] = limit;
  }
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  auto skeleton = writer_->GetSkeleton(*id);
  if (!skeleton.ok()) return FromStatus(skeleton.status());
  for (const auto& [name, limit] : limits) {
    if (skeleton->FindJoint(name) < 0) {
      Problem p = BadRequest("skeleton " + std::to_string(*id) + " has no joint '" + name + "'",
                             FieldPath("joints", name));
      p.extra["joint"] = name;
      return p;
    }
  }
  if (Status s = writer_->SetJointLimits(*id, limits); !s.ok()) return FromStatus(s);
  auto after = writer_->GetSkeleton(*id);
  if (!after.ok()) return FromStatus(after.status());
  SendJson(call.res, SkeletonJson(*after, 0));
  return {};
}

// ------------------------------------------------------------------ clips

Problem Service::Impl::ListClips(Call& call) {
  ClipQuery query;
  if (Problem p = GroupParam(call.query, query.group)) return p;
  if (Problem p = TagParams(call.query, query.tags)) return p;
  if (auto q = Param(call.query, "q")) query.text = *q;
  int64_t limit = options_.limits.default_page_size;
  if (Problem p = IntParam(call.query, "limit", 1, options_.limits.max_page_size, limit)) return p;
  if (auto cursor = Param(call.query, "cursor")) {
    auto after = DecodeCursor(*cursor);
    if (!after)
      return BadRequest("query parameter 'cursor' is not a cursor this service gave", "cursor");
    query.after_id = *after;
  }
  query.limit = static_cast<int>(limit) + 1;  // one more tells whether another page follows
  Snapshot snapshot;
  if (Problem p = ReadSnapshot(snapshot)) return p;
  auto clips = snapshot->QueryClips(query);
  if (!clips.ok()) return FromStatus(clips.status());
  const bool more = static_cast<int64_t>(clips->size()) > limit;
  if (more) clips->pop_back();
  json list = json::array();
  for (const ClipInfo& info : *clips) {
    json entry = ClipSummaryJson(info);
    entry["links"] = {{"self", "/v1/clips/" + std::to_string(info.id)}};
    list.push_back(std::move(entry));
  }
  json out = {{"clips", std::move(list)}, {"next_cursor", nullptr}};
  if (more) out["next_cursor"] = EncodeCursor(clips->back().id);
  SendJson(call.res, out);
  return {};
}

Problem Service::Impl::GetClip(Call& call) {
  Snapshot snapshot;
  std::optional<ClipInfo> info;
  if (Problem p = ReadClipSnapshot(snapshot, call.params[0], info)) return p;
  auto revision = snapshot->CurrentRevision(info->id);
  if (!revision.ok()) return FromStatus(revision.status());
  if (NotModified(call, ClipETag(info->id, *revision))) return {};
  json out = ClipJson(*info, *revision);
  auto analysis = snapshot->GetClipAnalysis(info->id);
  if (analysis.ok()) {
    out["analysis"] = AnalysisJson(*analysis);
  } else if (analysis.status().code() == StatusCode::kNotFound) {
    out["analysis"] = nullptr;
  } else {
    return FromStatus(analysis.status());
  }
  SendJson(call.res, out);
  return {};
}

Problem Service::Impl::PostClip(Call& call) {
  auto name = Param(call.query, "name");
  LimitPolicy policy = LimitPolicy::kReport;
  if (Problem p = LimitsParam(call.query, policy)) return p;
  ParsedMotion motion;
  {
    Snapshot snapshot;  // resolves a JSON clip's skeleton reference
    if (Problem p = ReadSnapshot(snapshot)) return p;
    if (Problem p = ParseMotionBody(call, name.value_or("upload"), options_.limits.work, *snapshot,
                                    motion)) {
      return p;
    }
  }
  Clip& clip = motion.clip;
  if (motion.keys) {  // the query's metadata goes to the keys, which the library stores
    KeyframeClip& keys = *motion.keys;
    if (name) keys.name = *name;
    if (Problem p = GroupParam(call.query, keys.group)) return p;
    if (Problem p = TagMapParams(call.query, keys.tags)) return p;
    if (auto description = Param(call.query, "description")) keys.description = *description;
  } else {
    if (name) clip.name = *name;
    if (Problem p = GroupParam(call.query, clip.group)) return p;
    if (Problem p = TagMapParams(call.query, clip.tags)) return p;
    if (auto description = Param(call.query, "description")) clip.description = *description;
  }

  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  auto transaction = writer_->BeginTransaction();
  if (!transaction.ok()) return FromStatus(transaction.status());
  auto skeleton_id = writer_->PutSkeleton(motion.skeleton);
  if (!skeleton_id.ok()) return FromStatus(skeleton_id.status());
  json limits;
  {
    auto stored = writer_->GetSkeleton(*skeleton_id);  // its limits rule (set before, maybe)
    if (!stored.ok()) return FromStatus(stored.status());
    if (Problem p = ApplyClipLimits(policy, *stored, motion, limits)) return p;
  }
  clip.skeleton_id = *skeleton_id;
  Result<int64_t> id = 0;
  if (motion.keys) {
    motion.keys->skeleton_id = *skeleton_id;
    id = writer_->PutKeyframeClip(*motion.keys);
  } else {
    id = writer_->PutClip(clip);
  }
  if (!id.ok()) return FromStatus(id.status());
  auto info = writer_->GetClipInfo(*id);
  if (!info.ok()) return FromStatus(info.status());
  if (Problem p = CommitAndReload(*transaction)) return p;
  call.res.set_header("Location", "/v1/clips/" + std::to_string(*id));
  call.res.set_header("ETag", ClipETag(*id, 1));
  json answer = ClipJson(*info, 1);
  answer["limits"] = std::move(limits);
  SendJson(call.res, answer, 201);
  return {};
}

Problem Service::Impl::PutClip(Call& call) {
  const std::string if_match = call.req.get_header_value("If-Match");
  if (if_match.empty()) {
    return MakeProblem(428,
                       "PUT /v1/clips/{id} needs an If-Match header with the clip's current "
                       "ETag (from GET /v1/clips/{id})");
  }
  LimitPolicy policy = LimitPolicy::kReport;
  if (Problem p = LimitsParam(call.query, policy)) return p;
  // The clip and its ETag as a reader sees them, then the body parsed, all before taking the
  // writer: a large body holds up no other write while it is parsed.
  ParsedMotion motion;
  {
    Snapshot snapshot;
    std::optional<ClipInfo> info;
    if (Problem p = ReadClipSnapshot(snapshot, call.params[0], info)) return p;
    int64_t revision = 0;
    if (Problem p = CheckIfMatch(*snapshot, *info, if_match, call.res, revision)) return p;
    if (Problem p = ParseMotionBody(call, info->name, options_.limits.work, *snapshot, motion)) {
      return p;
    }
  }
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  auto transaction = writer_->BeginTransaction();
  if (!transaction.ok()) return FromStatus(transaction.status());
  auto info = writer_->FindClip(call.params[0]);  // again: another write may have come first
  if (!info.ok()) return FromStatus(info.status());
  int64_t revision = 0;
  if (Problem p = CheckIfMatch(*writer_, *info, if_match, call.res, revision)) return p;
  auto skeleton_id = writer_->PutSkeleton(motion.skeleton);
  if (!skeleton_id.ok()) return FromStatus(skeleton_id.status());
  json limits;
  {
    auto stored = writer_->GetSkeleton(*skeleton_id);  // its limits rule (set before, maybe)
    if (!stored.ok()) return FromStatus(stored.status());
    if (Problem p = ApplyClipLimits(policy, *stored, motion, limits)) return p;
  }
  motion.clip.skeleton_id = *skeleton_id;
  Result<int64_t> next = 0;
  if (motion.keys) {
    motion.keys->skeleton_id = *skeleton_id;
    next = writer_->ReviseKeyframeClip(info->id, revision, *motion.keys, call.who.name);
  } else {
    next = writer_->ReviseClip(info->id, revision, motion.clip, call.who.name);
  }
  if (!next.ok()) return FromStatus(next.status());
  auto after = writer_->GetClipInfo(info->id);
  if (!after.ok()) return FromStatus(after.status());
  if (Problem p = CommitAndReload(*transaction)) return p;
  call.res.set_header("ETag", ClipETag(info->id, *next));
  json answer = ClipJson(*after, *next);
  answer["limits"] = std::move(limits);
  SendJson(call.res, answer);
  return {};
}

Problem Service::Impl::DeleteClip(Call& call) {
  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  auto transaction = writer_->BeginTransaction();
  if (!transaction.ok()) return FromStatus(transaction.status());
  auto info = writer_->FindClip(call.params[0]);
  if (!info.ok()) return FromStatus(info.status());
  const std::string if_match = call.req.get_header_value("If-Match");
  if (!if_match.empty()) {
    int64_t revision = 0;
    if (Problem p = CheckIfMatch(*writer_, *info, if_match, call.res, revision)) return p;
  }
  if (Status s = writer_->RemoveClip(info->id); !s.ok()) return FromStatus(s);
  if (Problem p = CommitAndReload(*transaction)) return p;
  call.res.status = 204;
  return {};
}

Problem Service::Impl::GetFrames(Call& call) {
  const std::string format = Param(call.query, "format").value_or("json");
  if (format != "json" && format != "f32") {
    return BadRequest("query parameter 'format': expected json or f32, found '" + format + "'",
                      "format");
  }
  Snapshot snapshot;
  std::optional<ClipInfo> info;
  if (Problem p = ReadClipSnapshot(snapshot, call.params[0], info)) return p;
  auto revision = snapshot->CurrentRevision(info->id);
  if (!revision.ok()) return FromStatus(revision.status());
  const int64_t frames = info->frame_count;
  int64_t from = 0, to = frames;
  if (Problem p = IntParam(call.query, "from", 0, frames - 1, from)) return p;
  if (Problem p = IntParam(call.query, "to", 1, frames, to)) return p;
  if (to <= from) {
    return BadRequest("query parameters 'from' and 'to': the range [" + std::to_string(from) +
                          ", " + std::to_string(to) + ") holds no frames",
                      "to");
  }
  const size_t n = static_cast<size_t>(to - from);
  if (format == "json" && static_cast<int64_t>(n) > options_.limits.max_json_frames) {
    return BadRequest("the range holds " + std::to_string(n) +
                          " frames; format=json returns at most " +
                          std::to_string(options_.limits.max_json_frames) +
                          " (page with from/to, or use format=f32)",
                      "to");
  }
  if (NotModified(call, ClipETag(info->id, *revision))) return {};
  const size_t joints = static_cast<size_t>(info->joint_count);
  const size_t total = static_cast<size_t>(frames);
  const bool translations = info->has_translations;
  const size_t first = static_cast<size_t>(from);
  // Offsets of the three arrays in the stored BLOB (docs/frame-blob.md).
  const size_t roots_at = kFrameBlobHeaderBytes;
  const size_t rotations_at = roots_at + 12 * total;
  const size_t locals_at = rotations_at + 16 * total * joints;
  Library& library = *snapshot;
  // The stored BLOB's header must say what the clip's record says.
  auto header_problem = [&](const uint8_t* header) -> Problem {
    const auto u32 = [&](int at) {
      return uint32_t{header[at]} | uint32_t{header[at + 1]} << 8 | uint32_t{header[at + 2]} << 16 |
             uint32_t{header[at + 3]} << 24;
    };
    if (std::memcmp(header, "MKBF", 4) == 0 && u32(4) == kFrameBlobVersion &&
        u32(8) == static_cast<uint32_t>(frames) && u32(12) == static_cast<uint32_t>(joints)) {
      return {};
    }
    return FromStatus(Status::Corruption("clip '" + info->name +
                                         "': the frames BLOB's header does not match its record"));
  };

  if (format == "f32") {
    // A frames BLOB (docs/frame-blob.md) of the requested frames, read straight into the
    // response: all frames are the stored BLOB itself (one read); a range is its header and
    // each array's part.
    std::string& body = call.res.body;
    body.assign(FrameBlobSize(static_cast<int>(n), info->joint_count, translations), '\0');
    uint8_t* out = reinterpret_cast<uint8_t*>(body.data());
    size_t at = 0;
    auto copy = [&](size_t offset, size_t bytes) {
      Status s = library.ReadFrameBlobBytes(info->id, offset, {out + at, bytes});
      at += bytes;
      return s;
    };
    Status s;
    if (n == total) {
      s = copy(0, body.size());
    } else {
      s = copy(0, kFrameBlobHeaderBytes);
      if (s.ok()) s = copy(roots_at + 12 * first, 12 * n);
      if (s.ok()) s = copy(rotations_at + 16 * joints * first, 16 * joints * n);
      if (s.ok() && translations) s = copy(locals_at + 12 * joints * first, 12 * joints * n);
    }
    if (!s.ok()) return FromStatus(s);
    if (Problem p = header_problem(out)) return p;
    const uint32_t count = static_cast<uint32_t>(n);
    for (int i = 0; i < 4; ++i) out[8 + i] = static_cast<uint8_t>(count >> (8 * i));
    call.res.set_header("Motionkb-Frame-Count", std::to_string(n));
    call.res.set_header("Motionkb-Joint-Count", std::to_string(joints));
    call.res.set_header("Motionkb-First-Frame", std::to_string(from));
    call.res.set_header("Motionkb-Fps", JsonText(json(info->fps)));
    call.res.set_header("Content-Type", "application/octet-stream");
    return {};
  }
  std::vector<uint8_t> blob;
  if (Status s = library.ReadFrameBlob(info->id, blob); !s.ok()) return FromStatus(s);
  if (blob.size() != FrameBlobSize(info->frame_count, info->joint_count, translations)) {
    return FromStatus(Status::Corruption("clip '" + info->name +
                                         "': frames BLOB size does not match its record"));
  }
  if (Problem p = header_problem(blob.data())) return p;
  const uint8_t* roots = blob.data() + roots_at;
  const uint8_t* rotations = blob.data() + rotations_at;
  const uint8_t* locals = blob.data() + locals_at;
  auto floats = [](const uint8_t* p, size_t count) {
    json out = json::array();
    for (size_t i = 0; i < count; ++i) {
      float v;
      std::memcpy(&v, p + 4 * i, 4);
      out.push_back(v);
    }
    return out;
  };
  json root_positions = json::array(), rotation_frames = json::array(),
       local_frames = json::array();
  for (size_t f = first; f < static_cast<size_t>(to); ++f) {
    root_positions.push_back(floats(roots + 12 * f, 3));
    json rot = json::array();
    for (size_t j = 0; j < joints; ++j) rot.push_back(floats(rotations + 16 * (f * joints + j), 4));
    rotation_frames.push_back(std::move(rot));
    if (translations) {
      json loc = json::array();
      for (size_t j = 0; j < joints; ++j) loc.push_back(floats(locals + 12 * (f * joints + j), 3));
      local_frames.push_back(std::move(loc));
    }
  }
  json out = {{"clip_id", info->id},
              {"revision", *revision},
              {"fps", info->fps},
              {"joint_count", info->joint_count},
              {"from", from},
              {"to", to},
              {"root_positions", std::move(root_positions)},
              {"rotations", std::move(rotation_frames)}};
  if (translations) out["translations"] = std::move(local_frames);
  SendJson(call.res, out);
  return {};
}

Problem Service::Impl::ListRevisions(Call& call) {
  Snapshot snapshot;
  std::optional<ClipInfo> info;
  if (Problem p = ReadClipSnapshot(snapshot, call.params[0], info)) return p;
  auto revisions = snapshot->ListRevisions(info->id);
  if (!revisions.ok()) return FromStatus(revisions.status());
  json list = json::array();
  for (const ClipRevision& r : *revisions) {
    list.push_back({{"revision", r.revision},
                    {"etag", ClipETag(info->id, r.revision)},
                    {"current", r.current},
                    {"created_at", r.created_at},
                    {"author", r.author},
                    {"skeleton_id", r.skeleton_id},
                    {"fps", r.fps},
                    {"frame_count", r.frame_count},
                    {"joint_count", r.joint_count},
                    {"has_translations", r.has_translations},
                    {"source_file", r.source_file},
                    {"content_hash", r.content_hash},
                    {"frames_kept", r.frames_kept}});
  }
  SendJson(call.res, {{"clip_id", info->id}, {"revisions", std::move(list)}});
  return {};
}

Problem Service::Impl::ExportClip(Call& call) {
  const std::string format_name = Param(call.query, "format").value_or("bvh");
  auto format = ParseExportFormat(format_name);
  if (!format) {
    return BadRequest("query parameter 'format': expected bvh, glb, gltf, csv or json, found '" +
                          format_name + "'",
                      "format");
  }
  ExportOptions options;
  options.format = *format;
  if (auto order = Param(call.query, "rotation_order")) {
    auto parsed = ParseEulerOrder(*order);
    if (!parsed) {
      return BadRequest("query parameter 'rotation_order': '" + *order +
                            "' is not an Euler order (XYZ, XZY, YXZ, YZX, ZXY, ZYX)",
                        "rotation_order");
    }
    options.rotation_order = *parsed;
  }
  double scale = 0.0;
  if (Problem p = NumberParam(call.query, "scale", 1e-6, 1e6, scale)) return p;
  options.bvh_scale = static_cast<float>(scale);
  Snapshot snapshot;
  std::optional<ClipInfo> info;
  if (Problem p = ReadClipSnapshot(snapshot, call.params[0], info)) return p;
  auto file = ExportClips(*snapshot, {"#" + std::to_string(info->id)}, "", options);
  if (!file.ok()) return FromStatus(file.status());
  const char* type = "application/octet-stream";
  switch (*format) {
    case ExportFormat::kBvh:
      type = "application/x-bvh";
      break;
    case ExportFormat::kGlb:
      type = "model/gltf-binary";
      break;
    case ExportFormat::kGltf:
      type = "model/gltf+json";
      break;
    case ExportFormat::kCsv:
      type = "text/csv";
      break;
    case ExportFormat::kJson:
      type = "application/json";
      break;
  }
  call.res.set_header("Content-Disposition",
                      "attachment; filename=\"" + SafeFileName(file->default_name) + "\"");
  SetBody(call.res, std::move(file->bytes), type);
  return {};
}

// ------------------------------------------------------------------ search

Problem Service::Impl::SearchClips(Call& call) {
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  if (Problem p = CheckObject(
          *body, "",
          {"types", "tags", "without_tags", "gaits", "speed", "stride", "cadence", "turn_rate_deg",
           "heading_deg", "travel_direction_deg", "duration", "text", "level", "limit"})) {
    return p;
  }
  SearchQuery query;
  if (Problem p = ReadStrings(
          *body, "types", 1024, "an array of group paths",
          [&](const std::string& text, const std::string& field) -> Problem {
            auto normalized = NormalizeGroupPath(text);
            if (!normalized.ok()) {
              return BadRequest("field '" + field + "': " + normalized.status().message(), field);
            }
            query.types.push_back(std::move(normalized).value());
            return {};
          })) {
    return p;
  }
  if (Problem p = ReadTags(*body, "tags", query.with_tags)) return p;
  if (Problem p = ReadTags(*body, "without_tags", query.without_tags)) return p;
  if (Problem p = ReadStrings(*body, "gaits", 64, "an array of gait names",
                              [&](const std::string& text, const std::string& field) -> Problem {
                                auto gait = ParseGaitClass(text);
                                if (!gait.ok()) {
                                  return BadRequest(
                                      "field '" + field + "': " + gait.status().message(), field);
                                }
                                query.gaits.push_back(*gait);
                                return {};
                              })) {
    return p;
  }
  for (const FactField& f : kFactFields) {
    if (Problem p = ReadFactQuery(*body, f.query, f.fact, f.angle, query)) return p;
  }
  if (body->contains("text")) {
    if (Problem p = ReadString((*body)["text"], "text", 1024, query.text)) return p;
  }
  if (body->contains("level")) {
    std::string level;
    if (Problem p = ReadString((*body)["level"], "level", 16, level)) return p;
    if (level == "clips") {
      query.level = SearchLevel::kClips;
    } else if (level == "segments") {
      query.level = SearchLevel::kSegments;
    } else if (level == "all") {
      query.level = SearchLevel::kAll;
    } else {
      return BadRequest("field 'level': expected clips, segments or all, found '" + level + "'",
                        "level");
    }
  }
  if (body->contains("limit")) {
    int64_t limit = 0;
    if (Problem p =
            ReadInteger((*body)["limit"], "limit", 1, options_.limits.max_page_size, limit)) {
      return p;
    }
    query.limit = static_cast<int>(limit);
  }
  if (Status s = ValidateQuery(query); !s.ok()) return FromStatus(s);
  const std::shared_ptr<const ClipIndex> index = Index();
  Result<SearchResult> result = Status::Internal("not searched");
  if (query.text.empty()) {
    result = Search(*index, query);  // the index alone: no library read
  } else {
    Snapshot snapshot;
    if (Problem p = ReadSnapshot(snapshot)) return p;
    result = Search(*snapshot, *index, query);
  }
  if (!result.ok()) return FromStatus(result.status());
  json out = SearchResultJson(*result);  // as `motionkb query search --json` prints it
  for (json& hit : out["hits"]) {
    hit["links"] = {{"clip", "/v1/clips/" + std::to_string(hit["clip_id"].get<int64_t>())}};
  }
  SendJson(call.res, out);
  return {};
}

// ------------------------------------------------------------------ import

Problem Service::Impl::Import(Call& call) {
  ImportOptions options;
  if (Problem p = GroupParam(call.query, options.group)) return p;
  if (auto pattern = Param(call.query, "pattern")) {
    auto parsed = NamePattern::Parse(*pattern);
    if (!parsed.ok()) {
      return BadRequest("query parameter 'pattern': " + parsed.status().message(), "pattern");
    }
    options.name_pattern = std::move(parsed).value();
  }
  if (Problem p = TagMapParams(call.query, options.tags)) return p;
  if (Problem p = MotionParams(call.query, options.bvh)) return p;
  if (Problem p = BoolParam(call.query, "replace", options.replace)) return p;
  if (Problem p = BoolParam(call.query, "stop_on_error", options.stop_on_error)) return p;
  if (Problem p = LimitsParam(call.query, options.limits)) return p;
  if (Problem p = BoolParam(call.query, "group_from_path", options.group_from_path)) return p;
  options.name = Param(call.query, "name").value_or("");
  options.prefix = Param(call.query, "prefix").value_or("");
  // A prefix that starts no valid name is refused before the body is read.
  if (!options.prefix.empty()) {
    ImportOptions prefix_only;
    prefix_only.prefix = options.prefix;
    if (Status valid = ValidateImport(prefix_only, {}); !valid.ok()) {
      return BadRequest("query parameter 'prefix': " + valid.message(), "prefix");
    }
  }
  options.work = options_.limits.work;

  const size_t limit = options_.limits.max_upload_bytes;
  const std::string length_header = call.req.get_header_value("Content-Length");
  if (!length_header.empty()) {
    uint64_t length = 0;
    auto [ptr, ec] =
        std::from_chars(length_header.data(), length_header.data() + length_header.size(), length);
    if (ec == std::errc() && length > limit) {
      call.res.set_header("Connection", "close");
      return MakeProblem(413, "the request body has " + length_header + " bytes; an import takes " +
                                  std::to_string(limit) + " at most");
    }
  }
  UploadDir dir;
  if (dir.path().empty()) return FromStatus(Status::IoError("cannot create an upload folder"));
  // Uploaded files, each in a folder of its own so that equal names do not collide.
  std::vector<std::string> files, names, folders;
  std::ofstream current;
  size_t received = 0;
  bool too_large = false, bad_name = false;
  std::string bad_part;
  auto open_file = [&](const std::string& name, const std::string& client_folder) {
    const std::string folder = dir.path() + "/" + std::to_string(files.size());
    fs::create_directory(folder);
    files.push_back(folder + "/" + name);
    names.push_back(name);
    folders.push_back(client_folder);
    current.close();
    current.open(files.back(), std::ios::binary);
  };
  auto append = [&](const char* data, size_t length) {
    received += length;
    if (received > limit) {
      too_large = true;
      return false;
    }
    current.write(data, static_cast<std::streamsize>(length));
    return true;
  };
  bool read = true;
  if (call.reader == nullptr) return BadRequest("the request body is empty; expected motion files");
  if (call.req.is_multipart_form_data()) {
    call.body_read = true;
    read = (*call.reader)(
        [&](const httplib::MultipartFormData& part) {
          const std::string name = SafeFileName(part.filename);
          if (name.empty()) {
            bad_name = true;
            bad_part = part.name;
            return false;
          }
          open_file(name, ClientFolder(part.filename));
          return true;
        },
        append);
  } else {
    const std::string media = MediaType(call.req.get_header_value("Content-Type"));
    const std::string name = SafeFileName(Param(call.query, "filename").value_or(""));
    if (name.empty()) {
      return BadRequest("a raw import body needs ?filename=NAME.bvh (or send multipart/form-data)",
                        "filename");
    }
    if (media == "application/json") {
      return MakeProblem(415, "POST /v1/import takes motion files, not JSON");
    }
    open_file(name, ClientFolder(Param(call.query, "filename").value_or("")));
    call.body_read = true;
    read = (*call.reader)(append);
  }
  current.close();
  if (too_large) {
    call.res.set_header("Connection", "close");
    return MakeProblem(413, "the import is larger than " + std::to_string(limit) + " bytes");
  }
  if (bad_name) {
    call.res.set_header("Connection", "close");
    return BadRequest("multipart part '" + bad_part + "' has no usable filename", bad_part);
  }
  if (!read) return BodyReadFailed(call.res);  // (the front answered a stalled body 408)
  if (files.empty()) return BadRequest("the import holds no files");
  MotionFileList list;
  for (size_t i = 0; i < files.size(); ++i) {
    list.files.push_back({.path = files[i], .in_folder = false, .folder = folders[i]});
  }
  if (Status valid = ValidateImport(options, list.files); !valid.ok()) {
    return BadRequest("query parameter 'name': " + valid.message(), "name");
  }

  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  const ImportReport report = ImportMotionFiles(*writer_, list, options);
  if (report.clips > 0) {
    if (Status s = ReloadIndex(); !s.ok()) return FromStatus(s);
  }
  lock.unlock();

  // Report paths as the client named them, never as the temporary folder.
  auto client_text = [&](std::string text) {
    for (size_t i = 0; i < files.size(); ++i) {
      for (size_t at = text.find(files[i]); at != std::string::npos; at = text.find(files[i])) {
        text.replace(at, files[i].size(), names[i]);
      }
    }
    return text;
  };
  json body = ImportReportJson(report, options.limits, client_text);
  std::string first_error;
  for (const FileReport& file : report.files) {
    if (!file.ok) {
      first_error = client_text(file.error);
      break;
    }
  }
  if (!report.commit_status.ok()) {
    Problem p = FromStatus(report.commit_status);
    p.detail = "nothing was stored: " + report.commit_status.message();
    p.extra["report"] = std::move(body);
    return p;
  }
  if (report.failed > 0) {
    Problem p = MakeProblem(
        422, std::to_string(report.failed) + " of " + std::to_string(report.files.size()) +
                 " files failed and stored nothing; the others were stored. First: " + first_error);
    p.extra["report"] = std::move(body);
    Problem from = FromStatus(Status::InvalidArgument(first_error));
    if (from.extra.contains("line")) p.extra["line"] = from.extra["line"];
    return p;
  }
  SendJson(call.res, body);
  return {};
}

// ------------------------------------------------------------------ sampling and blending

Problem Service::Impl::SamplePoses(Call& call) {
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  if (Problem p = CheckObject(*body, "", {"clip", "times", "wrap", "world"})) return p;
  if (!body->contains("clip")) return BadRequest("field 'clip': missing (it is required)", "clip");
  TimeWrap wrap = TimeWrap::kClamp;
  if (Problem p = ReadWrap(*body, wrap)) return p;
  bool world = false;
  if (Problem p = ReadBoolField(*body, "world", world)) return p;
  const auto times_it = body->find("times");
  if (times_it == body->end() || !times_it->is_array() || times_it->empty()) {
    return BadRequest("field 'times': expected a non-empty array of seconds", "times");
  }
  if (times_it->size() > kMaxSampleTimes) {
    return BadRequest("field 'times': " + std::to_string(times_it->size()) + " times; at most " +
                          std::to_string(kMaxSampleTimes),
                      "times");
  }
  std::vector<double> times(times_it->size());
  for (size_t i = 0; i < times.size(); ++i) {
    const std::string field = "times[" + std::to_string(i) + "]";
    if (Problem p = ReadNumber((*times_it)[i], field, -kMaxSampleTime, kMaxSampleTime, times[i])) {
      return p;
    }
  }
  LoadedClip loaded;
  {
    Snapshot snapshot;
    if (Problem p = ReadSnapshot(snapshot)) return p;
    if (Problem p = LoadClip(*snapshot, (*body)["clip"], "clip", loaded)) return p;
  }
  PoseBuffers pose(loaded.skeleton.joints.size());
  json poses = json::array();
  for (const double t : times) {
    if (Status s = SamplePose(loaded.clip, loaded.skeleton, t, wrap, pose.Span()); !s.ok()) {
      return FromStatus(s);
    }
    json entry = PoseJson(loaded.skeleton, pose, world);
    entry["time"] = t;
    poses.push_back(std::move(entry));
  }
  SendJson(call.res, {{"clip_id", loaded.info.id},
                      {"clip", loaded.info.name},
                      {"duration_seconds", loaded.info.duration_seconds()},
                      {"joints", JointNamesJson(loaded.skeleton)},
                      {"poses", std::move(poses)}});
  return {};
}

Problem Service::Impl::Blend(Call& call) {
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  std::string operation;
  if (!body->contains("operation")) {
    return BadRequest("field 'operation': missing (it is required)", "operation");
  }
  if (Problem p = ReadString((*body)["operation"], "operation", 32, operation)) return p;
  if (operation != "poses" && operation != "synth" && operation != "transition" &&
      operation != "fit_steps") {
    return BadRequest("field 'operation': expected poses, synth, transition or fit_steps, found '" +
                          operation + "'",
                      "operation");
  }
  // Storing the result needs the author role; a blend alone is a read.
  if (operation != "poses" && body->contains("save_as")) {
    if (Problem p = RequireAuthorForSave(call)) return p;
  }
  if (operation == "synth") return Synth(call, *body);
  if (operation == "transition") return BlendTransition(*this, call, *body);
  if (operation == "fit_steps") return BlendFitSteps(*this, call, *body);
  if (Problem p = CheckObject(*body, "", {"operation", "sources", "wrap", "world"})) return p;
  TimeWrap wrap = TimeWrap::kClamp;
  if (Problem p = ReadWrap(*body, wrap)) return p;
  bool world = false;
  if (Problem p = ReadBoolField(*body, "world", world)) return p;
  const auto sources_it = body->find("sources");
  if (sources_it == body->end() || !sources_it->is_array() || sources_it->empty()) {
    return BadRequest(
        "field 'sources': expected a non-empty array of {\"clip\", \"time\", \"weight\"}",
        "sources");
  }
  if (sources_it->size() > kMaxBlendSources) {
    return BadRequest("field 'sources': " + std::to_string(sources_it->size()) +
                          " sources; at most " + std::to_string(kMaxBlendSources),
                      "sources");
  }
  const size_t n = sources_it->size();
  std::vector<LoadedClip> clips;  // one per distinct clip name
  std::vector<size_t> clip_of(n);
  std::vector<double> times(n);
  std::vector<float> weights(n);
  {
    Snapshot snapshot;
    if (Problem p = ReadSnapshot(snapshot)) return p;
    std::map<std::string, size_t> by_name;
    for (size_t i = 0; i < n; ++i) {
      const json& source = (*sources_it)[i];
      const std::string at = "sources[" + std::to_string(i) + "]";
      if (Problem p = CheckObject(source, at, {"clip", "time", "weight"})) return p;
      for (const char* required : {"clip", "time"}) {
        if (!source.contains(required)) {
          return BadRequest("field '" + FieldPath(at, required) + "': missing (it is required)",
                            FieldPath(at, required));
        }
      }
      if (Problem p = ReadNumber(source["time"], FieldPath(at, "time"), -kMaxSampleTime,
                                 kMaxSampleTime, times[i])) {
        return p;
      }
      double weight = 1.0;
      if (source.contains("weight")) {
        if (Problem p = ReadNumber(source["weight"], FieldPath(at, "weight"), 0.0, 1e6, weight)) {
          return p;
        }
      }
      weights[i] = static_cast<float>(weight);
      const std::string key = source["clip"].is_string() ? source["clip"].get<std::string>() : "";
      auto found = by_name.find(key);
      if (found == by_name.end() || key.empty()) {
        LoadedClip loaded;
        if (Problem p = LoadClip(*snapshot, source["clip"], FieldPath(at, "clip"), loaded)) {
          return p;
        }
        if (!clips.empty() && !clips.front().skeleton.SameJoints(loaded.skeleton)) {
          return BadRequest("field '" + FieldPath(at, "clip") + "': clip '" + loaded.info.name +
                                "' has a skeleton of other joints than '" +
                                clips.front().info.name +
                                "' (joint names or parents differ; blended poses need the same "
                                "joints)",
                            FieldPath(at, "clip"));
        }
        // Another performer of the same rig: the first clip's skeleton (offsets) wins.
        if (!clips.empty() && loaded.info.skeleton_id != clips.front().info.skeleton_id) {
          auto carried = CarryClipOnto(loaded.clip, loaded.skeleton, clips.front().skeleton);
          if (!carried.ok()) return FromStatus(carried.status());
          loaded.clip = std::move(carried).value();
          loaded.skeleton = clips.front().skeleton;
        }
        found = by_name.emplace(key, clips.size()).first;
        clips.push_back(std::move(loaded));
      }
      clip_of[i] = found->second;
    }
  }
  double total = 0.0;
  for (const float w : weights) total += w;
  if (!(total > 0.0)) {
    return BadRequest("field 'sources': the weights sum to 0; at least one must be positive",
                      "sources");
  }
  const Skeleton& skeleton = clips.front().skeleton;
  const size_t joints = skeleton.joints.size();
  std::vector<PoseBuffers> sampled;
  sampled.reserve(n);
  std::vector<PoseView> views;
  views.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const LoadedClip& loaded = clips[clip_of[i]];
    sampled.emplace_back(joints);
    if (Status s = SamplePose(loaded.clip, loaded.skeleton, times[i], wrap, sampled.back().Span());
        !s.ok()) {
      return FromStatus(s);
    }
    views.push_back({sampled.back().root, sampled.back().rotations, sampled.back().translations});
  }
  PoseBuffers blended(joints);
  if (Status s = BlendPoses(views, weights, {}, blended.Span()); !s.ok()) return FromStatus(s);
  json used = json::array();
  for (size_t i = 0; i < n; ++i) {
    used.push_back({{"clip_id", clips[clip_of[i]].info.id},
                    {"clip", clips[clip_of[i]].info.name},
                    {"time", times[i]},
                    {"weight", weights[i] / total}});
  }
  SendJson(call.res, {{"operation", "poses"},
                      {"joints", JointNamesJson(skeleton)},
                      {"sources", std::move(used)},
                      {"pose", PoseJson(skeleton, blended, world)}});
  return {};
}

Problem Service::Impl::Synth(Call& call, const json& body) {
  if (Problem p = CheckObject(body, "",
                              {"operation", "types", "tags", "gait", "speed", "turn_rate_deg",
                               "duration", "max_sources", "correct", "format", "save_as"})) {
    return p;
  }
  std::optional<SaveAs> save;
  if (Problem p = ReadSaveAs(body, save)) return p;
  SynthesisRequest request;
  if (Problem p = ReadStrings(
          body, "types", 1024, "an array of group paths",
          [&](const std::string& text, const std::string& field) -> Problem {
            auto normalized = NormalizeGroupPath(text);
            if (!normalized.ok()) {
              return BadRequest("field '" + field + "': " + normalized.status().message(), field);
            }
            request.types.push_back(std::move(normalized).value());
            return {};
          })) {
    return p;
  }
  if (Problem p = ReadTags(body, "tags", request.tags)) return p;
  if (body.contains("gait")) {
    std::string text;
    if (Problem p = ReadString(body["gait"], "gait", 64, text)) return p;
    auto gait = ParseGaitClass(text);
    if (!gait.ok()) return BadRequest("field 'gait': " + gait.status().message(), "gait");
    request.gait = *gait;
  }
  if (!body.contains("speed"))
    return BadRequest("field 'speed': missing (it is required)", "speed");
  if (Problem p = ReadNumber(body["speed"], "speed", 1e-3, 100.0, request.speed)) return p;
  if (body.contains("turn_rate_deg")) {
    double degrees = 0.0;
    if (Problem p = ReadNumber(body["turn_rate_deg"], "turn_rate_deg", -3600.0, 3600.0, degrees)) {
      return p;
    }
    request.turn_rate = Radians(degrees);
  }
  if (body.contains("duration")) {
    if (Problem p = ReadNumber(body["duration"], "duration", 0.0, 600.0, request.duration)) {
      return p;
    }
  }
  if (body.contains("max_sources")) {
    int64_t sources = 0;
    if (Problem p = ReadInteger(body["max_sources"], "max_sources", 1, 3, sources)) return p;
    request.max_sources = static_cast<int>(sources);
  }
  if (Problem p = ReadBoolField(body, "correct", request.correct)) return p;
  request.limits = options_.limits.work;
  ExportFormat format = ExportFormat::kJson;
  if (Problem p = ReadClipFormat(body, format)) return p;

  std::optional<SynthesisResult> result;
  {
    // A reader connection without a transaction of ours: Synthesize reads in its own.
    auto lease = readers_.Acquire();
    if (!lease.ok()) return FromStatus(lease.status());
    const std::shared_ptr<const ClipIndex> index = Index();
    auto synthesized = Synthesize(**lease, *index, request);
    if (!synthesized.ok()) {
      const Status& s = synthesized.status();
      // The request names what no stored cycle covers: a 422 rather than a server error.
      if (s.code() == StatusCode::kNotFound || s.code() == StatusCode::kFailedPrecondition) {
        return MakeProblem(422, s.message());
      }
      return FromStatus(s);
    }
    result = std::move(synthesized).value();
  }
  SynthesisResult& r = *result;
  r.clip.name = "synth";
  r.clip.tags["synthesized"] = "speed";
  r.clip.description = "synthesized: " + DescribeRequest(request, r.sources.front().gait);
  const auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json facts = SynthesisJson(request, r);  // as `motionkb synth --json` prints it
  MadeClip made{.operation = "synth",
                .skeleton = &r.skeleton,
                .clip = std::move(r.clip),
                .facts = std::move(facts),
                .file_headers = {{"Motionkb-Measured-Speed", JsonText(finite(r.measured_speed))},
                                 {"Motionkb-Measured-Turn-Rate-Deg",
                                  JsonText(finite(Degrees(r.measured_turn_rate)))}},
                .long_field = "duration"};
  return AnswerMadeClip(*this, call, save, format, std::move(made));
}

}  // namespace motionkb
