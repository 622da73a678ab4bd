// A clip's motion out: GET /v1/clips/{id}/frames (JSON or a float32 frames BLOB),
// GET /v1/clips/{id}/export (BVH, glTF/GLB, CSV, JSON) and POST /v1/sample (poses at times).

#include <cstring>
#include <optional>
#include <utility>

#include "api/service/request_bodies.h"
#include "api/service/request_params.h"
#include "api/service/resource_views.h"
#include "api/service/responses.h"
#include "api/service/server_internal.h"
#include "app/clip_views.h"
#include "app/library_export.h"
#include "app/sample_clip.h"
#include "app/setting_spelling.h"
#include "base/json_text.h"
#include "db/frame_blob.h"
#include "motion/euler.h"

namespace motionkb {

using nlohmann::json;

namespace {

// The frames GET /v1/clips/{id}/frames answers: frames [from, to) of the clip, and where the
// three arrays lie in its stored BLOB (docs/frame-blob.md).
struct FrameRange {
  FrameRange(const ClipInfo& clip, int64_t revision, int64_t from, int64_t to)
      : info(&clip), revision(revision), from(from), to(to) {}
  const ClipInfo* info;
  int64_t revision;
  int64_t from, to;
  size_t n = static_cast<size_t>(to - from);
  size_t joints = static_cast<size_t>(info->joint_count);
  size_t total = static_cast<size_t>(info->frame_count);
  bool translations = info->has_translations;
  size_t first = static_cast<size_t>(from);
  // Offsets of the three arrays in the stored BLOB (docs/frame-blob.md).
  size_t roots_at = kFrameBlobHeaderBytes;
  size_t rotations_at = roots_at + 12 * total;
  size_t locals_at = rotations_at + 16 * total * joints;
};

// The stored BLOB's header must say what the clip's record says.
Problem CheckFrameBlobHeader(const FrameRange& range, const uint8_t* header) {
  const ClipInfo* info = range.info;
  const int64_t frames = info->frame_count;
  const size_t joints = range.joints;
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
}

// format=f32: a frames BLOB of the range, with its counts in headers.
Problem SendFramesF32(Library& library, const FrameRange& range, httplib::Response& res) {
  const ClipInfo* info = range.info;
  const size_t n = range.n, joints = range.joints, total = range.total, first = range.first;
  const bool translations = range.translations;
  const size_t roots_at = range.roots_at, rotations_at = range.rotations_at,
               locals_at = range.locals_at;
  const int64_t from = range.from;
  // A frames BLOB (docs/frame-blob.md) of the requested frames, read straight into the
  // response: all frames are the stored BLOB itself (one read); a range is its header and
  // each array's part.
  std::string& body = res.body;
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
  if (Problem p = CheckFrameBlobHeader(range, out)) return p;
  const uint32_t count = static_cast<uint32_t>(n);
  for (int i = 0; i < 4; ++i) out[8 + i] = static_cast<uint8_t>(count >> (8 * i));
  res.set_header("Motionkb-Frame-Count", std::to_string(n));
  res.set_header("Motionkb-Joint-Count", std::to_string(joints));
  res.set_header("Motionkb-First-Frame", std::to_string(from));
  res.set_header("Motionkb-Fps", JsonText(json(info->fps)));
  res.set_header("Content-Type", "application/octet-stream");
  return {};
}

// format=json: root positions, rotations and (when stored) translations per frame.
Problem SendFramesJson(Library& library, const FrameRange& range, httplib::Response& res) {
  const ClipInfo* info = range.info;
  const size_t joints = range.joints, first = range.first;
  const bool translations = range.translations;
  const size_t roots_at = range.roots_at, rotations_at = range.rotations_at,
               locals_at = range.locals_at;
  const int64_t from = range.from, to = range.to;
  std::vector<uint8_t> blob;
  if (Status s = library.ReadFrameBlob(info->id, blob); !s.ok()) return FromStatus(s);
  if (blob.size() != FrameBlobSize(info->frame_count, info->joint_count, translations)) {
    return FromStatus(Status::Corruption("clip '" + info->name +
                                         "': frames BLOB size does not match its record"));
  }
  if (Problem p = CheckFrameBlobHeader(range, blob.data())) return p;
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
              {"revision", range.revision},
              {"fps", info->fps},
              {"joint_count", info->joint_count},
              {"from", from},
              {"to", to},
              {"root_positions", std::move(root_positions)},
              {"rotations", std::move(rotation_frames)}};
  if (translations) out["translations"] = std::move(local_frames);
  SendJson(res, out);
  return {};
}

}  // namespace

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
  const FrameRange range(*info, *revision, from, to);
  if (format == "f32") return SendFramesF32(*snapshot, range, call.res);
  return SendFramesJson(*snapshot, range, call.res);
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

// POST /v1/sample: the body read into app/sample_clip.h SampleTimes, its view answered.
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
  SampleTimesRequest request{
      .times = std::vector<double>(times_it->size()), .wrap = wrap, .world = world};
  for (size_t i = 0; i < request.times.size(); ++i) {
    const std::string field = "times[" + std::to_string(i) + "]";
    if (Problem p =
            ReadNumber((*times_it)[i], field, -kMaxSampleTime, kMaxSampleTime, request.times[i])) {
      return p;
    }
  }
  StoredClip stored;
  {
    Snapshot snapshot;
    if (Problem p = ReadSnapshot(snapshot)) return p;
    if (Problem p = LoadClip(*snapshot, (*body)["clip"], "clip", stored)) return p;
  }
  auto sampled = SampleTimes(std::move(stored), request, FieldSpelling);
  if (!sampled.ok()) return FromStatus(sampled.status());
  SendJson(call.res, SampledTimesJson(*sampled));
  return {};
}

}  // namespace motionkb
