#include "app/library_export.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "exporters/mannequin.h"
#include "exporters/mesh_skinning.h"
#include "motion/group_path.h"
#include "motion/names.h"

namespace motionkb {

const char* ExportExtension(ExportFormat format) {
  switch (format) {
    case ExportFormat::kBvh:
      return ".bvh";
    case ExportFormat::kGlb:
      return ".glb";
    case ExportFormat::kGltf:
      return ".gltf";
    case ExportFormat::kCsv:
      return ".csv";
    case ExportFormat::kJson:
      return ".json";
  }
  return "";
}

namespace {

const char* FormatLabel(ExportFormat format) {
  switch (format) {
    case ExportFormat::kBvh:
      return "BVH";
    case ExportFormat::kCsv:
      return "CSV";
    case ExportFormat::kJson:
      return "JSON";
    case ExportFormat::kGlb:
    case ExportFormat::kGltf:
      break;
  }
  return "glTF";
}

}  // namespace

std::optional<ExportFormat> ParseExportFormat(std::string_view name) {
  if (name == "bvh") return ExportFormat::kBvh;
  if (name == "glb") return ExportFormat::kGlb;
  if (name == "gltf") return ExportFormat::kGltf;
  if (name == "csv") return ExportFormat::kCsv;
  if (name == "json") return ExportFormat::kJson;
  return std::nullopt;
}

Result<ExportedFile> ExportClips(Library& library, const std::vector<std::string>& names,
                                 const std::string& group, const ExportOptions& options) {
  if (names.empty() == group.empty()) {
    return Status::InvalidArgument("name the clips to export, or one --group");
  }
  std::vector<ClipInfo> infos;
  std::string label;
  if (!group.empty()) {
    auto normalized = NormalizeGroupPath(group == "/" ? "" : group);
    if (!normalized.ok()) return normalized.status();
    auto listed = library.ListClips(*normalized);
    if (!listed.ok()) return listed.status();
    if (listed->empty()) return Status::NotFound("group '" + group + "' holds no clips");
    infos = std::move(listed).value();
    const size_t slash = normalized->rfind('/');
    label = normalized->empty() ? "library"
                                : normalized->substr(slash == std::string::npos ? 0 : slash + 1);
  } else {
    for (const std::string& name : names) {
      auto info = library.FindClip(name);
      if (!info.ok()) return info.status();
      infos.push_back(std::move(info).value());
    }
    label = infos.front().name;
  }
  const bool one_clip_format = options.format == ExportFormat::kBvh ||
                               options.format == ExportFormat::kCsv ||
                               options.format == ExportFormat::kJson;
  if (one_clip_format && infos.size() != 1) {
    return Status::InvalidArgument(std::string(FormatLabel(options.format)) +
                                   " holds one clip, and " + std::to_string(infos.size()) +
                                   " were named; export them as glb or gltf, or one at a time");
  }

  // Clips grouped by skeleton, in the order the skeletons first appear.
  std::vector<std::unique_ptr<Skeleton>> skeletons;
  std::vector<std::vector<std::unique_ptr<Clip>>> clips;
  std::vector<std::vector<std::unique_ptr<ClipAnalysis>>> analyses;  // glTF: parallel to clips
  const bool gltf = options.format == ExportFormat::kGlb || options.format == ExportFormat::kGltf;
  std::map<int64_t, size_t> index_of;
  ExportedFile out;
  for (const ClipInfo& info : infos) {
    auto [it, added] = index_of.try_emplace(info.skeleton_id, skeletons.size());
    if (added) {
      auto skeleton = library.GetSkeleton(info.skeleton_id);
      if (!skeleton.ok()) return skeleton.status();
      skeletons.push_back(std::make_unique<Skeleton>(std::move(skeleton).value()));
      clips.emplace_back();
      analyses.emplace_back();
    }
    if (gltf) {
      auto analysis = library.GetClipAnalysis(info.id);
      if (!analysis.ok() && analysis.status().code() != StatusCode::kNotFound) {
        return analysis.status();
      }
      analyses[it->second].push_back(
          analysis.ok() ? std::make_unique<ClipAnalysis>(std::move(analysis).value()) : nullptr);
    }
    auto clip = library.ReadClip(info.id);
    if (!clip.ok()) return clip.status();
    out.frames += clip->frame_count();
    clips[it->second].push_back(std::make_unique<Clip>(std::move(clip).value()));
  }
  out.clips = static_cast<int>(infos.size());
  out.characters = static_cast<int>(skeletons.size());
  // A name becomes a file in the working folder: never a path (a group's '/' or an older
  // library's "../x" turn into '_').
  out.default_name = SafeFileStem(label) + ExportExtension(options.format);

  if (options.format == ExportFormat::kJson) {
    // An authored clip goes out as its keys, so that it reopens as keys.
    auto keys = library.GetKeyframeClip(infos.front().id);
    if (keys.ok()) {
      MOTIONKB_RETURN_IF_ERROR(WriteJsonKeyframeClip(
          *skeletons[0], *keys, {.skeleton_reference = options.json_skeleton_reference},
          out.bytes));
      return out;
    }
    if (keys.status().code() != StatusCode::kNotFound) return keys.status();
  }
  std::vector<ExportCharacter> characters(skeletons.size());
  for (size_t s = 0; s < skeletons.size(); ++s) {
    characters[s].skeleton = skeletons[s].get();
    for (const auto& clip : clips[s]) characters[s].clips.push_back(clip.get());
    for (const auto& analysis : analyses[s]) characters[s].analyses.push_back(analysis.get());
  }
  MOTIONKB_RETURN_IF_ERROR(EncodeClips(characters, options, out.bytes, &out.external_buffer));
  return out;
}

Status EncodeClips(const std::vector<ExportCharacter>& characters, const ExportOptions& options,
                   std::string& bytes, std::string* external_buffer) {
  size_t clip_count = 0;
  for (const ExportCharacter& character : characters) {
    if (character.skeleton == nullptr || character.clips.empty()) {
      return Status::InvalidArgument("every character to export needs a skeleton and a clip");
    }
    clip_count += character.clips.size();
  }
  if (clip_count == 0) return Status::InvalidArgument("no clips to export");
  const bool one_clip_format = options.format == ExportFormat::kBvh ||
                               options.format == ExportFormat::kCsv ||
                               options.format == ExportFormat::kJson;
  if (one_clip_format && clip_count != 1) {
    return Status::InvalidArgument(std::string(FormatLabel(options.format)) +
                                   " holds one clip, not " + std::to_string(clip_count));
  }
  const Skeleton& first_skeleton = *characters[0].skeleton;
  const Clip& first_clip = *characters[0].clips[0];
  switch (options.format) {
    case ExportFormat::kBvh:
      return WriteBvh(first_skeleton, first_clip,
                      {.rotation_order = options.rotation_order, .scale = options.bvh_scale},
                      bytes);
    case ExportFormat::kCsv:
      return WriteCsvTable(first_skeleton, first_clip,
                           {.order = options.rotation_order, .layout = options.csv_layout}, bytes);
    case ExportFormat::kJson:
      return WriteJsonClip(first_skeleton, first_clip,
                           {.skeleton_reference = options.json_skeleton_reference}, bytes);
    case ExportFormat::kGlb:
    case ExportFormat::kGltf:
      break;
  }

  std::vector<BodyMesh> bodies(characters.size());
  std::vector<GltfCharacter> gltf_characters(characters.size());
  std::map<std::string, int> name_count;
  for (const ExportCharacter& character : characters) ++name_count[character.skeleton->name];
  for (size_t s = 0; s < characters.size(); ++s) {
    const Skeleton& skeleton = *characters[s].skeleton;
    GltfCharacter& character = gltf_characters[s];
    character.skeleton = &skeleton;
    // Two skeletons with one name get their record ids, so skins can be told apart.
    character.name = name_count[skeleton.name] > 1
                         ? skeleton.name + " #" + std::to_string(skeleton.id)
                         : skeleton.name;
    character.clips = characters[s].clips;
    character.analyses = characters[s].analyses;
    if (options.mesh == "none") continue;
    Result<BodyMesh> body = options.mesh == "mannequin" ? BuildMannequin(skeleton, character.clips)
                                                        : ReadBodyMesh(options.mesh, skeleton);
    if (!body.ok()) return body.status();
    bodies[s] = std::move(body).value();
    character.body = &bodies[s];
  }
  GltfExportOptions gltf;
  gltf.container =
      options.format == ExportFormat::kGlb ? GltfContainer::kGlb : GltfContainer::kGltf;
  gltf.interpolation = options.interpolation;
  gltf.buffer_uri = options.buffer_uri;
  return WriteGltf(gltf_characters, gltf, bytes, external_buffer);
}

Status WriteFileAtomically(const std::string& path, const std::string& bytes) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      return Status::IoError(path + ": cannot write");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    return Status::IoError(path + ": " + ec.message());
  }
  return Status::Ok();
}

}  // namespace motionkb
