#include "app/clip_output.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "app/library_export.h"
#include "base/content_hash.h"
#include "motion/group_path.h"

namespace motionkb {
namespace {

// The format output.path's extension names (any case); nullopt for none of them.
std::optional<ExportFormat> FormatOfPath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) return std::nullopt;
  ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ParseExportFormat(ext);
}

}  // namespace

std::string FramesHash(const Clip& clip) {
  std::string bytes;
  const auto append = [&bytes](const auto& values) {
    bytes.append(reinterpret_cast<const char*>(values.data()),
                 values.size() * sizeof(values.front()));
  };
  append(clip.root_positions);
  append(clip.rotations);
  append(clip.translations);
  return ContentHash(bytes);
}

Status ValidateClipOutput(const ClipOutput& output) {
  if (output.path.empty() && output.save_as.empty()) {
    return Status::InvalidArgument(
        "say where the clip goes: -o FILE (.bvh, .json, .glb, .gltf, .csv) and/or --save-as NAME");
  }
  if (!output.path.empty() && !FormatOfPath(output.path)) {
    return Status::InvalidArgument("-o " + output.path +
                                   ": unknown extension (use .bvh, .json, .glb, .gltf or .csv)");
  }
  if (output.save_as.empty() && (!output.group.empty() || output.replace)) {
    return Status::InvalidArgument(std::string(output.replace ? "--replace" : "--group") +
                                   " applies to the stored clip; add --save-as NAME");
  }
  if (!output.group.empty()) {
    auto group = NormalizeGroupPath(output.group);
    if (!group.ok()) return Status::InvalidArgument("--group: " + group.status().message());
  }
  return Status::Ok();
}

Result<int64_t> WriteClipOutput(Library& library, const Skeleton& skeleton, Clip clip,
                                const ClipOutput& output) {
  MOTIONKB_RETURN_IF_ERROR(ValidateClipOutput(output));
  clip.skeleton_id = skeleton.id;
  std::string bytes;
  if (!output.path.empty()) {
    ExportOptions options;
    options.format = *FormatOfPath(output.path);
    Status encoded = EncodeClips({{&skeleton, {&clip}, {}}}, options, bytes);
    if (!encoded.ok()) return Status(encoded.code(), output.path + ": " + encoded.message());
  }
  if (output.save_as.empty()) {
    MOTIONKB_RETURN_IF_ERROR(WriteFileAtomically(output.path, bytes));
    return int64_t{0};
  }

  // Stored and written together: the clip is committed only once the file is in place.
  auto group = NormalizeGroupPath(output.group);
  if (!group.ok()) return group.status();
  clip.id = 0;
  clip.name = output.save_as;
  clip.group = *group;
  clip.source_file =
      output.path.empty() ? "" : std::filesystem::path(output.path).filename().string();
  clip.content_hash = output.path.empty() ? FramesHash(clip) : ContentHash(bytes);
  auto transaction = library.BeginTransaction();
  if (!transaction.ok()) return transaction.status();
  auto id = library.PutClip(clip, {.replace = output.replace});
  if (!id.ok()) return id.status();
  if (!output.path.empty()) MOTIONKB_RETURN_IF_ERROR(WriteFileAtomically(output.path, bytes));
  MOTIONKB_RETURN_IF_ERROR(transaction->Commit());
  return *id;
}

}  // namespace motionkb
