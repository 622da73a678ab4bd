#include "api/library_export.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "db/group_path.h"
#include "importers/mannequin.h"
#include "importers/mesh_skinning.h"

namespace motionkb {
namespace {

const char* Extension(ExportFormat format) {
  switch (format) {
    case ExportFormat::kBvh:
      return ".bvh";
    case ExportFormat::kGlb:
      return ".glb";
    case ExportFormat::kGltf:
      return ".gltf";
    case ExportFormat::kCsv:
      return ".csv";
  }
  return "";
}

}  // namespace

std::optional<ExportFormat> ParseExportFormat(std::string_view name) {
  if (name == "bvh") return ExportFormat::kBvh;
  if (name == "glb") return ExportFormat::kGlb;
  if (name == "gltf") return ExportFormat::kGltf;
  if (name == "csv") return ExportFormat::kCsv;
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
  const bool one_clip_format =
      options.format == ExportFormat::kBvh || options.format == ExportFormat::kCsv;
  if (one_clip_format && infos.size() != 1) {
    return Status::InvalidArgument(
        std::string(options.format == ExportFormat::kBvh ? "BVH" : "CSV") +
        " holds one clip, and " + std::to_string(infos.size()) +
        " were named; export them as glb or gltf, or one at a time");
  }

  // Clips grouped by skeleton, in the order the skeletons first appear.
  std::vector<std::unique_ptr<Skeleton>> skeletons;
  std::vector<std::vector<std::unique_ptr<Clip>>> clips;
  std::map<int64_t, size_t> index_of;
  ExportedFile out;
  for (const ClipInfo& info : infos) {
    auto [it, added] = index_of.try_emplace(info.skeleton_id, skeletons.size());
    if (added) {
      auto skeleton = library.GetSkeleton(info.skeleton_id);
      if (!skeleton.ok()) return skeleton.status();
      skeletons.push_back(std::make_unique<Skeleton>(std::move(skeleton).value()));
      clips.emplace_back();
    }
    auto clip = library.ReadClip(info.id);
    if (!clip.ok()) return clip.status();
    out.frames += clip->frame_count();
    clips[it->second].push_back(std::make_unique<Clip>(std::move(clip).value()));
  }
  out.clips = static_cast<int>(infos.size());
  out.characters = static_cast<int>(skeletons.size());
  out.default_name = label + Extension(options.format);

  if (options.format == ExportFormat::kBvh) {
    MOTIONKB_RETURN_IF_ERROR(WriteBvh(
        *skeletons[0], *clips[0][0],
        {.rotation_order = options.rotation_order, .scale = options.bvh_scale}, out.bytes));
    return out;
  }
  if (options.format == ExportFormat::kCsv) {
    MOTIONKB_RETURN_IF_ERROR(
        WriteCsvTable(*skeletons[0], *clips[0][0],
                      {.order = options.rotation_order, .layout = options.csv_layout}, out.bytes));
    return out;
  }

  std::vector<BodyMesh> bodies(skeletons.size());
  std::vector<GltfCharacter> characters(skeletons.size());
  std::map<std::string, int> name_count;
  for (const auto& skeleton : skeletons) ++name_count[skeleton->name];
  for (size_t s = 0; s < skeletons.size(); ++s) {
    GltfCharacter& character = characters[s];
    character.skeleton = skeletons[s].get();
    // Two skeletons with one name get their record ids, so skins can be told apart.
    character.name = name_count[skeletons[s]->name] > 1
                         ? skeletons[s]->name + " #" + std::to_string(skeletons[s]->id)
                         : skeletons[s]->name;
    for (const auto& clip : clips[s]) character.clips.push_back(clip.get());
    if (options.mesh == "none") continue;
    Result<BodyMesh> body = options.mesh == "mannequin"
                                ? BuildMannequin(*skeletons[s], character.clips)
                                : ReadBodyMesh(options.mesh, *skeletons[s]);
    if (!body.ok()) return body.status();
    bodies[s] = std::move(body).value();
    character.body = &bodies[s];
  }
  GltfExportOptions gltf;
  gltf.container =
      options.format == ExportFormat::kGlb ? GltfContainer::kGlb : GltfContainer::kGltf;
  gltf.interpolation = options.interpolation;
  MOTIONKB_RETURN_IF_ERROR(WriteGltf(characters, gltf, out.bytes));
  return out;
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
