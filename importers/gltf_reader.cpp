#include "importers/gltf_reader.h"

#include <filesystem>
#include <unordered_set>

#include "base/file_bytes.h"
#include "importers/gltf_document.h"
#include "importers/gltf_extras.h"

namespace motionkb {
namespace gltf_internal {
namespace {

constexpr size_t kMaxNodes = 100'000;

}  // namespace

Result<ImportedMotions> Reader::Run() {
  if (model_.nodes.size() > kMaxNodes) {
    return Error("the file has " + std::to_string(model_.nodes.size()) +
                 " nodes (motionkb reads at most " + std::to_string(kMaxNodes) + ")");
  }
  MOTIONKB_RETURN_IF_ERROR(BuildHierarchy());
  std::vector<int> seeds;
  int skin = -1;
  MOTIONKB_RETURN_IF_ERROR(ChooseSeeds(seeds, skin));
  MOTIONKB_RETURN_IF_ERROR(BuildJoints(seeds, skin));
  MOTIONKB_RETURN_IF_ERROR(BuildRest(skin));
  BuildEndSites();

  // The rig's name: motionkb's extras, else the skin's name, else the root joint's (never the
  // file's: the record is shared by every file of the rig).
  skeleton_.name = skeleton_.joints.front().name;
  skeleton_.unit_scale = 1.0f;
  if (skin >= 0) {
    gltf_extras::SkeletonFacts facts = gltf_extras::ReadSkeletonExtras(model_.skins[skin].extras);
    if (!facts.name && !facts.unit_scale) {
      facts = gltf_extras::ReadSkeletonExtras(model_.nodes[joint_nodes_[0]].extras);
    }
    if (facts.name) {
      skeleton_.name = *facts.name;
    } else if (!model_.skins[skin].name.empty()) {
      skeleton_.name = model_.skins[skin].name;
    }
    if (facts.unit_scale) skeleton_.unit_scale = *facts.unit_scale;
  }
  Status valid = skeleton_.Validate();
  if (!valid.ok()) return Error(valid.message());

  ImportedMotions out;
  out.notes = std::move(notes_);
  for (size_t a = 0; a < model_.animations.size(); ++a) {
    MOTIONKB_RETURN_IF_ERROR(ReadAnimation(static_cast<int>(a), out));
  }
  if (out.clips.empty() && skin_index_ >= 0) {
    out.skeleton = std::move(skeleton_);
    return out;
  }
  if (out.clips.empty()) {
    return Error(model_.animations.empty() ? "the file has no animations"
                                           : "no animation of the file animates the skeleton");
  }
  std::unordered_set<std::string> names;
  for (Clip& clip : out.clips) {
    if (!names.insert(clip.name).second) {
      std::string renamed;
      for (int k = 2; renamed.empty() || names.count(renamed); ++k) {
        renamed = clip.name + "_" + std::to_string(k);
      }
      out.notes.push_back("two animations are named '" + clip.name + "'; the second became '" +
                          renamed + "'");
      clip.name = renamed;
      names.insert(renamed);
    }
    valid = clip.Validate(skeleton_);
    if (!valid.ok()) return Error(valid.message());
  }
  out.skeleton = std::move(skeleton_);
  return out;
}

}  // namespace gltf_internal

namespace fs = std::filesystem;
using gltf_internal::LoadModel;
using gltf_internal::Model;
using gltf_internal::Reader;

Result<ImportedMotions> ParseGltf(std::string_view bytes, std::string_view file_label,
                                  const std::string& base_dir, const GltfImportOptions& options) {
  const std::string label(file_label);
  Model model;
  MOTIONKB_RETURN_IF_ERROR(LoadModel(bytes, label, base_dir, model));
  Reader reader(model, label, bytes, options);
  return reader.Run();
}

Result<std::vector<ImportedMotions>> ParseGltfCharacters(std::string_view bytes,
                                                         std::string_view file_label,
                                                         const std::string& base_dir,
                                                         const GltfImportOptions& options) {
  const std::string label(file_label);
  Model model;
  MOTIONKB_RETURN_IF_ERROR(LoadModel(bytes, label, base_dir, model));
  std::vector<ImportedMotions> out;
  if (model.skins.size() < 2 || !options.skin.empty()) {
    Reader reader(model, label, bytes, options);
    auto one = reader.Run();
    if (!one.ok()) return one.status();
    out.push_back(std::move(one).value());
    return out;
  }
  std::string names;
  for (size_t s = 0; s < model.skins.size(); ++s) {
    names += (s ? ", '" : "'") + model.skins[s].name + "'";
  }
  std::vector<std::string> notes = {"the file has " + std::to_string(model.skins.size()) +
                                    " skins (" + names + "); imported each as its own skeleton"};
  std::vector<bool> read(model.animations.size(), false);
  for (size_t s = 0; s < model.skins.size(); ++s) {
    Reader reader(model, label, bytes, options, static_cast<int>(s));
    auto character = reader.Run();
    if (!character.ok()) return character.status();
    for (int a : reader.animations_read()) read[a] = true;
    notes.insert(notes.end(), character->notes.begin(), character->notes.end());
    character->notes.clear();
    if (character->clips.empty()) {
      notes.push_back("skin " + std::to_string(s) + " ('" + model.skins[s].name +
                      "') has no animation; not imported");
      continue;
    }
    out.push_back(std::move(character).value());
  }
  for (size_t a = 0; a < read.size(); ++a) {
    if (read[a]) continue;
    const std::string& name = model.animations[a].name;
    notes.push_back("animation " + std::to_string(a) + (name.empty() ? "" : " ('" + name + "')") +
                    " animates no joint of any skin; skipped");
  }
  if (out.empty()) {
    return Status::InvalidArgument(label + ": " +
                                   (model.animations.empty()
                                        ? "the file has no animations"
                                        : "no animation of the file animates any of its skins"));
  }
  // Clip names unique within the file, across its characters too.
  std::unordered_set<std::string> taken;
  for (ImportedMotions& character : out) {
    for (Clip& clip : character.clips) {
      if (taken.insert(clip.name).second) continue;
      std::string renamed;
      for (int k = 2; renamed.empty() || taken.count(renamed); ++k) {
        renamed = clip.name + "_" + std::to_string(k);
      }
      notes.push_back("two animations are named '" + clip.name + "'; the second became '" +
                      renamed + "'");
      clip.name = renamed;
      taken.insert(renamed);
    }
  }
  out.front().notes = std::move(notes);
  return out;
}

Result<std::vector<ImportedMotions>> ReadGltfCharacters(const std::string& path,
                                                        const GltfImportOptions& options) {
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  const fs::path file(path);
  std::string base = file.parent_path().string();
  if (base.empty()) base = ".";
  return ParseGltfCharacters(*bytes, path, base, options);
}

Result<ImportedMotions> ReadGltfFile(const std::string& path, const GltfImportOptions& options) {
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  const fs::path file(path);
  std::string base = file.parent_path().string();
  if (base.empty()) base = ".";
  return ParseGltf(*bytes, path, base, options);
}

}  // namespace motionkb
