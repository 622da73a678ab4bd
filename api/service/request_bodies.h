#pragma once
// Request bodies read into what the handlers take: an uploaded motion (BVH, glTF or a JSON
// clip), the fields the JSON operations share (string arrays, tags, booleans, wrap, a clip by
// name, save_as, format), and the client file names of uploads. A malformed body is a 400
// naming the field; a clip that does not exist is a 404 naming it.

#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/service/problem.h"
#include "api/service/server_internal.h"
#include "app/library_export.h"
#include "app/stored_clip.h"
#include "base/work_limits.h"
#include "db/library.h"
#include "motion/keyframe_clip.h"
#include "query/pose.h"
#include "query/search.h"

namespace motionkb {

// A file name as a client gave it, reduced to its last path segment; "" when unusable.
// The folder part of a client's file name ("walk/back" of "walk/back/01.bvh", '\\' read as '/'),
// for ?group_from_path; the group rules check its segments ("..", "." are refused there).
std::string ClientFolder(std::string_view name);
std::string SafeFileName(std::string_view name);

// A motion body parsed into a skeleton and one clip; `keys` is set for a JSON clip in the
// keyframe form (then `clip` is unused: the library bakes the keys).
struct ParsedMotion {
  Skeleton skeleton;
  Clip clip;
  std::optional<KeyframeClip> keys;
  std::string file_name;  // as messages name the upload (?filename= or NAME.bvh)
};

// A .gltf body's buffers must be embedded (data: URIs): a service cannot fetch the files a
// buffer names beside the upload. GLB bytes, and JSON that does not parse (the glTF reader
// names its error), pass.
Problem CheckEmbeddedBuffers(std::string_view body, const std::string& file_name);

// The body of POST or PUT /v1/clips: a glTF file or a JSON clip (docs/json-clip.md, its
// skeleton reference resolved in `library` by app/skeleton_reference.h, no files read) by
// content type, else BVH (with ?scale= and ?up=), named by ?filename= or else by `stem` and its
// type's extension.
Problem ParseMotionBody(const Service::Impl::Call& call, const std::string& stem,
                        const WorkLimits& work, Library& library, ParsedMotion& out);

// The strings of the array body[key] (none when absent), each at most `max_length` bytes,
// handed to take(text, field) with field naming the item ("tags[2]"); take may refuse one.
template <class Take>
Problem ReadStrings(const nlohmann::json& body, const char* key, size_t max_length,
                    const char* expected, Take take) {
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

Problem ReadTags(const nlohmann::json& body, const char* key, std::vector<TagFilter>& out);

// body[key] as a boolean into `out` (unchanged when absent).
Problem ReadBoolField(const nlohmann::json& body, const char* key, bool& out);

// body["wrap"]: "clamp" (the default) or "loop".
Problem ReadWrap(const nlohmann::json& body, TimeWrap& out);

// The clip named by body field `field` (a name or #id), read with its skeleton
// (app/stored_clip.h); a 404 naming the field when there is no such clip.
Problem LoadClip(Library& library, const nlohmann::json& value, const std::string& field,
                 StoredClip& out);

// How many times POST /v1/sample takes, and how many sources a pose blend; and how far from
// zero a time may be.
inline constexpr size_t kMaxSampleTimes = 10000;
inline constexpr size_t kMaxBlendSources = 64;
inline constexpr double kMaxSampleTime = 1e7;  // seconds, either sign

// Where POST /v1/blend stores the clip it made: the body's save_as {"name", "group", "tags"}.
struct SaveAs {
  std::string name;
  std::string group;
  std::map<std::string, std::string> tags;
};

// body.save_as into `out` (unset when absent); 400s name the field.
Problem ReadSaveAs(const nlohmann::json& body, std::optional<SaveAs>& out);

// body.format: json (the default), bvh or glb.
Problem ReadClipFormat(const nlohmann::json& body, ExportFormat& out);

}  // namespace motionkb
