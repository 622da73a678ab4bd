#include "api/service/request_bodies.h"

#include <algorithm>
#include <filesystem>
#include <utility>

#include "api/service/request_params.h"
#include "app/skeleton_reference.h"
#include "base/content_hash.h"
#include "base/json_text.h"
#include "importers/bvh_reader.h"
#include "importers/gltf_reader.h"
#include "importers/json_clip.h"
#include "motion/group_path.h"

namespace motionkb {

using nlohmann::json;
namespace fs = std::filesystem;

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
        // The service reads no files: a reference is a stored skeleton's id or name.
        [&](const std::string& reference) {
          return ResolveSkeletonReference(library, reference, std::nullopt);
        },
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

Problem ReadBoolField(const json& body, const char* key, bool& out) {
  const auto it = body.find(key);
  if (it == body.end()) return {};
  if (!it->is_boolean()) {
    return BadRequest("field '" + std::string(key) + "': expected true or false", key);
  }
  out = it->get<bool>();
  return {};
}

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

Problem LoadClip(Library& library, const json& value, const std::string& field, StoredClip& out) {
  std::string id;
  if (Problem p = ReadString(value, field, 1024, id)) return p;
  auto stored = LoadStoredClip(library, id);
  if (!stored.ok()) {
    if (stored.status().code() == StatusCode::kNotFound) {
      Problem missing = MakeProblem(404, "field '" + field + "': " + stored.status().message());
      missing.extra["field"] = field;
      return missing;
    }
    return FromStatus(stored.status());
  }
  out = std::move(stored).value();
  return {};
}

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

}  // namespace motionkb
