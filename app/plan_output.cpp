#include "app/plan_output.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>
#include <utility>

#include "app/clip_output.h"
#include "app/library_export.h"
#include "app/plan_views.h"
#include "base/json_text.h"
#include "motion/group_path.h"
#include "motion/names.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

// Each character's skeleton and clip named after it, so that the glTF skins, the animations
// and the JSON clips carry the scene's names, at the scene's fps.
struct NamedCharacter {
  Skeleton skeleton;
  Clip clip;
};

Result<std::vector<NamedCharacter>> NamedCharacters(const PlanResult& result) {
  if (result.characters.empty()) return Status::InvalidArgument("the plan has no characters");
  std::vector<NamedCharacter> out(result.characters.size());
  for (size_t c = 0; c < result.characters.size(); ++c) {
    const CharacterPlan& plan = result.characters[c];
    if (plan.clip.frame_count() == 0) {
      return Status::InvalidArgument("character " + plan.name + " has no frames");
    }
    out[c].skeleton = plan.skeleton;
    out[c].skeleton.name = plan.name;
    out[c].clip = plan.clip;
    out[c].clip.name = plan.name;
    out[c].clip.fps = result.fps;
  }
  return out;
}

}  // namespace

std::optional<PlanFormat> ParsePlanFormat(std::string_view name) {
  if (name == "glb") return PlanFormat::kGlb;
  if (name == "gltf") return PlanFormat::kGltf;
  if (name == "bvh") return PlanFormat::kBvh;
  if (name == "json") return PlanFormat::kJson;
  return std::nullopt;
}

PlanFormat PlanFormatOfPath(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".glb") return PlanFormat::kGlb;
  if (ext == ".gltf") return PlanFormat::kGltf;
  if (ext == ".json") return PlanFormat::kJson;
  return PlanFormat::kBvh;
}

Status EncodePlanGltf(const PlanResult& result, PlanFormat format, const std::string& mesh,
                      std::string& bytes) {
  if (format != PlanFormat::kGlb && format != PlanFormat::kGltf) {
    return Status::InvalidArgument("EncodePlanGltf writes glb or gltf");
  }
  auto named = NamedCharacters(result);
  if (!named.ok()) return named.status();
  std::vector<ExportCharacter> characters;
  for (const NamedCharacter& character : *named) {
    characters.push_back({&character.skeleton, {&character.clip}, {}});
  }
  ExportOptions options;
  options.format = format == PlanFormat::kGlb ? ExportFormat::kGlb : ExportFormat::kGltf;
  options.mesh = mesh;
  return EncodeClips(characters, options, bytes);
}

Result<std::string> PlanJsonText(const PlanResult& result) {
  auto named = NamedCharacters(result);
  if (!named.ok()) return named.status();
  // The clips are spliced in as WriteJsonClip wrote them (its floats read back bit-identical).
  std::string text = "{\"report\": " + JsonText(PlanReportJson(result)) + ",\n\"clips\": [";
  for (size_t c = 0; c < named->size(); ++c) {
    std::string clip;
    MOTIONKB_RETURN_IF_ERROR(WriteJsonClip((*named)[c].skeleton, (*named)[c].clip, {}, clip));
    while (!clip.empty() && (clip.back() == '\n' || clip.back() == ' ')) clip.pop_back();
    text += (c == 0 ? "\n" : ",\n") + clip;
  }
  text += "]}\n";
  return text;
}

Result<std::vector<std::string>> WritePlanOutput(const PlanResult& result,
                                                 const PlanOutput& output) {
  if (output.path.empty()) return Status::InvalidArgument("say where the plan goes: -o PATH");
  std::string bytes;
  switch (output.format) {
    case PlanFormat::kGlb:
    case PlanFormat::kGltf:
      MOTIONKB_RETURN_IF_ERROR(EncodePlanGltf(result, output.format, output.mesh, bytes));
      break;
    case PlanFormat::kJson: {
      auto text = PlanJsonText(result);
      if (!text.ok()) return text.status();
      bytes = std::move(text).value();
      break;
    }
    case PlanFormat::kBvh: {
      auto named = NamedCharacters(result);
      if (!named.ok()) return named.status();
      std::error_code error;
      fs::create_directories(output.path, error);
      if (error || !fs::is_directory(output.path)) {
        return Status::IoError(output.path + ": cannot make the folder for the BVH files" +
                               (error ? ": " + error.message() : ""));
      }
      // Encode every file before writing any, so that a failure leaves no partial set behind.
      std::vector<std::pair<std::string, std::string>> files;
      ExportOptions bvh_options;
      bvh_options.format = ExportFormat::kBvh;
      for (const NamedCharacter& character : *named) {
        std::string bvh;
        Status encoded =
            EncodeClips({{&character.skeleton, {&character.clip}, {}}}, bvh_options, bvh);
        if (!encoded.ok())
          return Status(encoded.code(), character.clip.name + ": " + encoded.message());
        files.emplace_back(
            (fs::path(output.path) / (SafeFileStem(character.clip.name) + ".bvh")).string(),
            std::move(bvh));
      }
      std::vector<std::string> written;
      for (const auto& [path, text] : files) {
        MOTIONKB_RETURN_IF_ERROR(WriteFileAtomically(path, text));
        written.push_back(path);
      }
      return written;
    }
  }
  MOTIONKB_RETURN_IF_ERROR(WriteFileAtomically(output.path, bytes));
  return std::vector<std::string>{output.path};
}

Result<std::vector<int64_t>> SavePlanClips(Library& library, const PlanResult& result,
                                           const PlanSave& save) {
  auto group = NormalizeGroupPath(save.group);
  if (!group.ok()) return group.status();
  auto named = NamedCharacters(result);
  if (!named.ok()) return named.status();
  auto transaction = library.BeginTransaction();
  if (!transaction.ok()) return transaction.status();
  std::vector<int64_t> ids;
  for (NamedCharacter& character : *named) {
    Clip& clip = character.clip;
    if (character.skeleton.id == 0) {
      auto skeleton = library.PutSkeleton(character.skeleton);
      if (!skeleton.ok()) return skeleton.status();
      character.skeleton.id = *skeleton;
    }
    clip.id = 0;
    clip.skeleton_id = character.skeleton.id;
    clip.name = save.prefix + clip.name;
    clip.group = *group;
    clip.source_file = "";
    clip.content_hash = FramesHash(clip);
    clip.description = "planned: character " + character.skeleton.name + " of a scene";
    auto id = library.PutClip(clip, {.replace = save.replace});
    if (!id.ok()) return Status(id.status().code(), clip.name + ": " + id.status().message());
    ids.push_back(*id);
  }
  MOTIONKB_RETURN_IF_ERROR(transaction->Commit());
  return ids;
}

}  // namespace motionkb
