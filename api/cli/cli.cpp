#include "api/cli/cli.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>

#include "api/cli/cli_analysis.h"
#include "api/cli/cli_authoring.h"
#include "api/cli/cli_bench.h"
#include "api/cli/cli_blend.h"
#include "api/cli/cli_locomotion.h"
#include "api/cli/cli_plan.h"
#include "api/cli/cli_skeleton.h"
#include "api/cli/cli_support.h"
#include "app/clip_show.h"
#include "app/clip_views.h"
#include "app/json_views.h"
#include "app/library_export.h"
#include "app/library_import.h"
#include "app/manage_groups.h"
#include "app/tag_clips.h"
#include "base/format.h"
#include "db/library.h"
#include "exporters/bvh_writer.h"
#include "motion/group_path.h"

namespace motionkb {
namespace {

using nlohmann::json;

struct Globals {
  std::string library = "library.mkb";
  bool json = false;
};

Result<std::unique_ptr<Library>> OpenLibrary(const Globals& globals, bool create,
                                             bool read_only = false) {
  OpenOptions options;
  options.create_if_missing = create;
  options.read_only = read_only;
  return Library::Open(globals.library, options);
}

std::string TagsText(const std::map<std::string, std::string>& tags) {
  std::string out;
  for (const auto& [key, value] : tags) {
    if (!out.empty()) out += ' ';
    out += value.empty() ? key : key + "=" + value;
  }
  return out.empty() ? "(none)" : out;
}

// `show`'s words for a unit; the others by importers/bvh_reader.h UnitName ("CMU unit").
std::string UnitWords(float scale) {
  if (scale == 1.0f) return "metres";
  if (scale == 0.01f) return "centimetres";
  if (scale == 0.001f) return "millimetres";
  return UnitName(scale);
}

// ------------------------------------------------------------------ init

int CmdInit(const Globals& g) {
  if (std::filesystem::exists(g.library)) {
    return Fail(g.library + " already exists; remove it first or choose another --library");
  }
  auto library = OpenLibrary(g, true);
  if (!library.ok()) return Fail(library.status());
  std::printf("created library %s (schema version %d)\n", g.library.c_str(),
              (*library)->schema_version());
  return 0;
}

// ------------------------------------------------------------------ import

struct ImportArgs {
  std::vector<std::string> paths;
  std::string group;
  std::string pattern;
  std::vector<std::string> tags;
  float scale = 0.0f;
  std::string up = "y";
  bool stop_on_error = false;
  bool replace = false;
  std::string skin;
  double fps = 0.0;
  std::string skeleton;
  std::string limits = "report";  // --limits: the joint-limit policy
  WorkLimits work;                // --max-fps, --max-frames, ...
  std::string skeleton_dir;       // --skeleton-dir
  std::string name;               // --name: the one file's clip
  std::string prefix;             // --prefix: before every clip name
  bool group_from_path = false;   // --group-from-path: sub-folders become groups
};

// Skipped files by reason: the count and the first few paths of each (--json lists them all).
void PrintSkipped(const ImportReport& report) {
  constexpr int kShown = 3;
  std::vector<std::pair<std::string, std::vector<std::string>>> by_reason;
  for (const SkippedFile& file : report.skipped) {
    auto it = std::find_if(by_reason.begin(), by_reason.end(),
                           [&](const auto& entry) { return entry.first == file.reason; });
    if (it == by_reason.end()) it = by_reason.insert(by_reason.end(), {file.reason, {}});
    it->second.push_back(file.path);
  }
  for (const auto& [reason, paths] : by_reason) {
    std::printf("  skipped %zu: %s:", paths.size(), reason.c_str());
    for (size_t i = 0; i < paths.size() && i < kShown; ++i) std::printf(" %s", paths[i].c_str());
    if (paths.size() > kShown)
      std::printf(" and %zu more (--json lists them)", paths.size() - kShown);
    std::printf("\n");
  }
}

int CmdImport(const Globals& g, const ImportArgs& args) {
  ImportOptions options;
  auto group = NormalizeGroupPath(args.group);
  if (!group.ok()) return Fail(group.status());
  options.group = *group;
  if (!args.pattern.empty()) {
    auto pattern = NamePattern::Parse(args.pattern);
    if (!pattern.ok()) return Fail(pattern.status());
    options.name_pattern = std::move(pattern).value();
  }
  auto tags = ParseTags(args.tags);
  if (!tags.ok()) return Fail(tags.status());
  options.tags = std::move(tags).value();
  options.bvh.scale = args.scale;
  options.bvh.up = args.up == "z" ? UpAxis::kZ : UpAxis::kY;
  options.stop_on_error = args.stop_on_error;
  options.replace = args.replace;
  options.gltf.skin = args.skin;
  options.gltf.fps = args.fps;
  options.csv.fps = args.fps;
  options.csv_skeleton = args.skeleton;
  options.work = args.work;
  options.skeleton_dir = args.skeleton_dir;
  options.name = args.name;
  options.prefix = args.prefix;
  options.group_from_path = args.group_from_path;
  auto policy = ParseLimitPolicy(args.limits);  // (CLI::IsMember has checked the word)
  if (!policy.ok()) return Fail(policy.status());
  options.limits = *policy;

  const MotionFileList files = FindMotionFiles(args.paths);
  if (files.files.empty()) {
    return Fail("no motion files (.bvh, .gltf, .glb) found in " + args.paths.front() +
                (files.skipped.empty()
                     ? std::string()
                     : " (" + std::to_string(files.skipped.size()) + " other files skipped)"));
  }
  // A name for a folder, a prefix that starts no valid name: a wrong command line.
  if (Status valid = ValidateImport(options, files.files); !valid.ok()) {
    std::fprintf(stderr, "motionkb: %s\n", valid.message().c_str());
    return kExitUsage;
  }
  const bool existed = std::filesystem::exists(g.library);
  auto library = OpenLibrary(g, true);
  if (!library.ok()) return Fail(library.status());
  if (!existed && !g.json) std::fprintf(stderr, "created library %s\n", g.library.c_str());
  const bool terminal = isatty(STDERR_FILENO) != 0;
  const auto started = std::chrono::steady_clock::now();
  ImportProgress progress = [&](const FileReport& file, size_t done, size_t total,
                                int64_t bytes_done, int64_t bytes_total) {
    if (g.json) return;
    if (terminal) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const double rate = elapsed > 0 ? bytes_done / elapsed : 0.0;
      const double left = rate > 0 ? (bytes_total - bytes_done) / rate : 0.0;
      std::fprintf(stderr, "\r\033[K%zu/%zu files  %s/s  %s left  %s", done, total,
                   FormatBytes(static_cast<int64_t>(rate)).c_str(), FormatDuration(left).c_str(),
                   std::filesystem::path(file.path).filename().c_str());
      if (!file.ok) std::fprintf(stderr, "\r\033[KFAILED %s\n", file.error.c_str());
      if (done == total) std::fprintf(stderr, "\r\033[K");
    } else if (file.ok && !file.skipped.empty()) {
      std::fprintf(stderr, "skipped %s\n", file.path.c_str());
    } else if (file.ok) {
      std::fprintf(stderr, "%s %s -> %s%s%s (%d frames)%s\n", file.unchanged ? "unchanged" : "ok",
                   file.path.c_str(), file.group.empty() ? "" : (file.group + "/").c_str(),
                   file.clip_name.c_str(),
                   file.clips.size() > 1
                       ? (" and " + std::to_string(file.clips.size() - 1) + " more clips").c_str()
                       : "",
                   file.frames,
                   file.unit_detected ? (", unit " + file.unit + " (detected)").c_str() : "");
    } else {
      std::fprintf(stderr, "FAILED %s\n", file.error.c_str());
    }
    for (const std::string& note : file.notes) {
      if (note == file.skipped) continue;  // the summary gives the reason
      std::fprintf(stderr, "  note: %s: %s\n", file.path.c_str(), note.c_str());
    }
    if (const std::string limits = LimitSummary(file, options.limits); !limits.empty()) {
      std::fprintf(stderr, "  %s: %s\n", file.clamped ? "clamped" : "warning", limits.c_str());
    }
  };
  const ImportReport report = ImportMotionFiles(**library, files, options, progress);

  if (g.json) {
    json out = ImportReportJson(report, options.limits);
    out["library"] = g.library;
    PrintJson(out);
  } else {
    // The rate only over files read whole: refused files would make it nonsense.
    const std::optional<double> mbps = report.megabytes_per_second();
    char rate[32] = "";
    if (mbps) std::snprintf(rate, sizeof rate, " (%.1f MB/s)", *mbps);
    std::printf("%s %zu files into %s: %d clips, %lld frames, %s in %.2f s%s",
                report.commit_status.ok() ? "imported" : "read", report.files.size(),
                g.library.c_str(), report.clips, static_cast<long long>(report.frames),
                FormatBytes(report.bytes).c_str(), report.seconds, rate);
    if (report.unchanged > 0) std::printf(", %d unchanged", report.unchanged);
    std::printf(", %d failed, %zu skipped\n", report.failed, report.skipped.size());
    for (const FileReport& file : report.files) {
      if (!file.ok) std::printf("  failed: %s\n", file.error.c_str());
    }
    PrintSkipped(report);
    if (report.stopped_early && report.commit_status.ok()) {
      std::printf("stopped at the first failure (--stop-on-error)\n");
    }
    if (!report.commit_status.ok()) {
      std::printf("nothing was stored: %s\n", report.commit_status.message().c_str());
    }
  }
  return report.ok() ? 0 : kExitFailure;
}

// ------------------------------------------------------------------ ls

void PrintGroup(const GroupNode& node, int depth, const std::vector<ClipInfo>* clips) {
  const std::string label = std::string(static_cast<size_t>(depth) * 2, ' ') +
                            (node.path.empty() ? "/" : node.name + "/");
  std::printf("%-40s %7lld %9lld %12s\n", label.c_str(), static_cast<long long>(node.clips),
              static_cast<long long>(node.frames), FormatDuration(node.seconds).c_str());
  for (const GroupNode& child : node.children) PrintGroup(child, depth + 1, clips);
  if (clips != nullptr) {
    for (const ClipInfo& clip : *clips) {
      if (clip.group != node.path) continue;
      const std::string name = std::string(static_cast<size_t>(depth + 1) * 2, ' ') + clip.name;
      std::printf("%-40s %7s %9d %12s\n", name.c_str(), "", clip.frame_count,
                  FormatDuration(clip.duration_seconds()).c_str());
    }
  }
}

int CmdLs(const Globals& g, const std::string& group, bool with_clips) {
  auto library = OpenLibrary(g, false, true);
  if (!library.ok()) return Fail(library.status());
  auto listing = ListLibrary(**library, group, with_clips || g.json);
  if (!listing.ok()) return Fail(listing.status());
  std::error_code ec;
  const auto file_bytes = static_cast<int64_t>(std::filesystem::file_size(g.library, ec));
  if (g.json) {
    json out = LibraryListingJson(*listing);
    out["library_bytes"] = ec ? 0 : file_bytes;
    PrintJson(out);
    return 0;
  }
  const GroupNode& tree = listing->tree;
  std::printf("%-40s %7s %9s %12s\n", "GROUP", "CLIPS", "FRAMES", "DURATION");
  PrintGroup(tree, 0, with_clips ? &listing->clips : nullptr);
  std::printf("\n%lld clips, %lld frames, %s; %zu skeletons; library %s\n",
              static_cast<long long>(tree.clips), static_cast<long long>(tree.frames),
              FormatDuration(tree.seconds).c_str(), listing->skeletons,
              FormatBytes(ec ? 0 : file_bytes).c_str());
  return 0;
}

// ------------------------------------------------------------------ show

int CmdShow(const Globals& g, const std::string& name) {
  auto library = OpenLibrary(g, false, true);
  if (!library.ok()) return Fail(library.status());
  if (g.json) {
    auto detail = ShowClip(**library, {.clip = name});
    if (!detail.ok()) return Fail(detail.status());
    PrintJson(ClipDetailJson(*detail));
    return 0;
  }
  auto info = (*library)->FindClip(name);
  if (!info.ok()) return Fail(info.status());
  auto skeleton = (*library)->GetSkeleton(info->skeleton_id);
  if (!skeleton.ok()) return Fail(skeleton.status());
  std::printf("clip          %s (#%lld)\n", info->name.c_str(), static_cast<long long>(info->id));
  std::printf("group         %s\n", info->group.empty() ? "/" : info->group.c_str());
  std::printf("frames        %d at %g fps, %s\n", info->frame_count, info->fps,
              FormatDuration(info->duration_seconds()).c_str());
  std::printf("skeleton      #%lld %s: %d joints, %zu end sites, imported from %s\n",
              static_cast<long long>(skeleton->id), skeleton->name.c_str(), skeleton->joint_count(),
              skeleton->end_sites.size(), UnitWords(skeleton->unit_scale).c_str());
  std::string joint_names;
  for (const Joint& joint : skeleton->joints) {
    if (!joint_names.empty()) joint_names += ' ';
    joint_names += joint.name;
  }
  std::printf("joints        %s\n", joint_names.c_str());
  std::printf("animates      %s\n", info->has_translations
                                        ? "rotations and translations of every joint"
                                        : "rotations of every joint, root position");
  std::printf("tags          %s\n", TagsText(info->tags).c_str());
  if (!info->description.empty()) std::printf("description   %s\n", info->description.c_str());
  std::printf("source        %s (%s)\n", info->source_file.c_str(), info->content_hash.c_str());
  std::printf("stored        %s of frames\n", FormatBytes(info->frames_bytes).c_str());
  PrintClipAnalysis(**library, *info, *skeleton);
  return 0;
}

// ------------------------------------------------------------------ export

struct ExportArgs {
  std::vector<std::string> clips;
  std::string group;
  std::string format;  // "" : from the output's extension, else bvh
  std::string output;
  std::string order = "ZXY";
  float scale = 0.0f;
  std::string mesh = "mannequin";
  std::string interpolation = "linear";
  std::string layout = "long";
  bool external_buffers = false;  // .gltf: the buffer as a .bin beside it
};

int CmdExport(const Globals& g, const ExportArgs& args) {
  std::string format_name = args.format;
  if (format_name.empty()) {
    std::string ext = std::filesystem::path(args.output).extension().string();
    if (!ext.empty()) ext.erase(0, 1);
    format_name = ParseExportFormat(ext) ? ext : "bvh";
  }
  const auto format = ParseExportFormat(format_name);
  if (!format)
    return Fail("unknown export format '" + format_name + "' (use bvh, glb, gltf, csv or json)");
  auto order = ParseEulerOrder(args.order);
  if (!order) return Fail("unknown rotation order '" + args.order + "' (use XYZ, ZXY, ...)");
  ExportOptions options;
  options.format = *format;
  options.mesh = args.mesh;
  options.interpolation =
      args.interpolation == "step" ? GltfInterpolation::kStep : GltfInterpolation::kLinear;
  options.rotation_order = *order;
  options.bvh_scale = args.scale;
  options.csv_layout = args.layout == "wide" ? CsvLayout::kWide : CsvLayout::kLong;
  std::string bin_path;  // --external-buffers: the .bin beside the .gltf
  if (args.external_buffers) {
    if (*format != ExportFormat::kGltf) return Fail("--external-buffers is for .gltf files");
    if (args.output.empty() || args.output == "-") {
      return Fail("--external-buffers needs -o FILE.gltf (the .bin is written beside it)");
    }
    bin_path = std::filesystem::path(args.output).replace_extension(".bin").string();
    if (bin_path == args.output) return Fail("--external-buffers: -o must not end in .bin");
    options.buffer_uri = GltfFileUri(std::filesystem::path(bin_path).filename().string());
  }
  auto library = OpenLibrary(g, false, true);
  if (!library.ok()) return Fail(library.status());
  auto exported = ExportClips(**library, args.clips, args.group, options);
  if (!exported.ok()) return Fail(exported.status());
  if (args.output == "-") {
    std::fwrite(exported->bytes.data(), 1, exported->bytes.size(), stdout);
    return 0;
  }
  const std::string path = args.output.empty() ? exported->default_name : args.output;
  if (!bin_path.empty()) {  // first, so that the .gltf never names a missing .bin
    Status written = WriteFileAtomically(bin_path, exported->external_buffer);
    if (!written.ok()) return Fail(written);
    std::fprintf(stderr, "wrote %s (the buffer, %s)\n", bin_path.c_str(),
                 FormatBytes(static_cast<int64_t>(exported->external_buffer.size())).c_str());
  }
  Status written = WriteFileAtomically(path, exported->bytes);
  if (!written.ok()) return Fail(written);
  std::fprintf(stderr, "wrote %s (%d clip%s of %d skeleton%s, %lld frames, %s)\n", path.c_str(),
               exported->clips, exported->clips == 1 ? "" : "s", exported->characters,
               exported->characters == 1 ? "" : "s", static_cast<long long>(exported->frames),
               FormatBytes(static_cast<int64_t>(exported->bytes.size())).c_str());
  return 0;
}

// ------------------------------------------------------------------ mv, rm, tag

int CmdMv(const Globals& g, const std::string& name, const std::string& group,
          const std::string& new_name) {
  auto library = OpenLibrary(g, false);
  if (!library.ok()) return Fail(library.status());
  auto before = (*library)->FindClip(name);
  if (!before.ok()) return Fail(before.status());
  auto moved = MoveClip(**library, name, group, new_name);
  if (!moved.ok()) return Fail(moved.status());
  std::printf("moved %s to %s/%s\n", before->name.c_str(), moved->group.c_str(),
              moved->name.c_str());
  return 0;
}

int CmdRm(const Globals& g, const std::vector<std::string>& names, const std::string& group) {
  if (names.empty() == group.empty()) return Fail("name clips to remove, or one --group");
  auto library = OpenLibrary(g, false);
  if (!library.ok()) return Fail(library.status());
  if (!group.empty()) {
    Status removed = RemoveGroup(**library, group);
    if (!removed.ok()) return Fail(removed);
    std::printf("removed group %s\n", group.c_str());
    return 0;
  }
  Status removed = RemoveClips(**library, names);
  if (!removed.ok()) return Fail(removed);
  std::printf("removed %zu clip%s\n", names.size(), names.size() == 1 ? "" : "s");
  return 0;
}

int CmdTag(const Globals& g, const std::string& name, const std::vector<std::string>& set_tags,
           const std::vector<std::string>& remove) {
  auto set = ParseTags(set_tags);
  if (!set.ok()) return Fail(set.status());
  auto library = OpenLibrary(g, false);
  if (!library.ok()) return Fail(library.status());
  auto after = TagClip(**library, name, *set, remove);
  if (!after.ok()) return Fail(after.status());
  std::printf("%s: %s\n", after->name.c_str(), TagsText(after->tags).c_str());
  return 0;
}

// ------------------------------------------------------------------ check

int CmdCheck(const Globals& g) {
  auto library = OpenLibrary(g, false, true);
  if (!library.ok()) return Fail(library.status());
  auto report = (*library)->Check();
  if (!report.ok()) return Fail(report.status());
  if (g.json) {
    PrintJson({{"ok", report->ok()},
               {"clips_checked", report->clips_checked},
               {"skeletons_checked", report->skeletons_checked},
               {"problems", report->problems}});
  } else {
    for (const std::string& problem : report->problems)
      std::printf("problem: %s\n", problem.c_str());
    std::printf("%s: %lld clips and %lld skeletons checked, %zu problem%s\n", g.library.c_str(),
                static_cast<long long>(report->clips_checked),
                static_cast<long long>(report->skeletons_checked), report->problems.size(),
                report->problems.size() == 1 ? "" : "s");
  }
  return report->ok() ? 0 : kExitFailure;
}

// ------------------------------------------------------------------ repair

int CmdRepair(const Globals& g) {
  auto library = OpenLibrary(g, false);
  if (!library.ok()) return Fail(library.status());
  auto transaction = (*library)->BeginTransaction();
  if (!transaction.ok()) return Fail(transaction.status());
  auto changed = (*library)->RepairText();
  if (!changed.ok()) return Fail(changed.status());
  Status committed = transaction->Commit();
  if (!committed.ok()) return Fail(committed);
  if (g.json) {
    PrintJson({{"changed", *changed}});
  } else {
    for (const std::string& line : *changed) std::printf("repaired %s\n", line.c_str());
    std::printf("%s: %zu value%s repaired\n", g.library.c_str(), changed->size(),
                changed->size() == 1 ? "" : "s");
  }
  return 0;
}

// The parsed arguments of the library commands this file runs; they live until `run` has run.
struct CoreArgs {
  ImportArgs import;
  std::string ls_group;
  bool ls_clips = false;
  std::string show_name;
  ExportArgs export_args;
  std::string mv_name, mv_group, mv_rename;
  std::vector<std::string> rm_names;
  std::string rm_group;
  std::string tag_name;
  std::vector<std::string> tag_set, tag_remove;
};

// init and import.
void AddStoreCommands(CLI::App& app, Globals& g, CoreArgs& args, std::function<int()>& run) {
  auto* init = app.add_subcommand("init", "create an empty library");
  init->callback([&] { run = [&] { return CmdInit(g); }; });

  auto* import_cmd = app.add_subcommand(
      "import",
      "import BVH, glTF/GLB, CSV or JSON clip files, or folders (recursively: .bvh .gltf .glb)");
  import_cmd->add_option("paths", args.import.paths, "files and folders")->required();
  import_cmd->add_option("--group", args.import.group, "group for the clips (a/b/c)");
  import_cmd->add_option("--group-from-name", args.import.pattern,
                         "file-name pattern, e.g. 'dataset-1_{group}_{style}_{_}': {group} is the "
                         "group (below --group), {name} the clip name, {_} ignored, any other "
                         "{key} the tag key=value");
  import_cmd->add_option("--tag", args.import.tags, "tag every clip key=value (repeatable)");
  import_cmd->add_option("--name", args.import.name,
                         "the clip name of the one file imported (default: the file's stem)");
  import_cmd->add_option("--prefix", args.import.prefix,
                         "put this before every clip name (cmu_: walk.bvh becomes cmu_walk)");
  import_cmd->add_flag("--group-from-path", args.import.group_from_path,
                       "folders: a file's sub-folder (a/b) becomes its group, below --group");
  import_cmd
      ->add_option("--scale", args.import.scale,
                   "metres per file unit (default: detect from the rest pose)")
      ->check(CLI::PositiveNumber);
  import_cmd->add_option("--up", args.import.up, "the files' up axis")
      ->check(CLI::IsMember({"y", "z"}));
  import_cmd->add_flag("--stop-on-error", args.import.stop_on_error,
                       "stop at the first failed file (earlier files are kept)");
  import_cmd->add_flag("--replace", args.import.replace, "replace clips that have the same name");
  import_cmd->add_option("--skin", args.import.skin,
                         "glTF: the skin (character) to import, by name (default: the first)");
  import_cmd
      ->add_option("--fps", args.import.fps,
                   "glTF: resample animations at this rate (default: extras.fps, else 30); "
                   "CSV: the table's rate (default: from its time column)")
      ->check(CLI::PositiveNumber);
  import_cmd->add_option("--skeleton", args.import.skeleton,
                         "CSV: the table animates this clip's skeleton (default: the one stored "
                         "skeleton with the table's joints)");
  AddImportLimitsOption(*import_cmd, args.import.limits);
  AddWorkLimitOptions(*import_cmd, args.import.work);
  import_cmd->add_option("--skeleton-dir", args.import.skeleton_dir,
                         "JSON clips: a folder skeleton references may name files in, besides the "
                         "clip's own folder");
  AddJsonFlag(*import_cmd, g.json, "print the report as JSON");
  // (Not named `import`: clang-format reads that C++20 keyword as a module import and breaks
  // the braces after it.)
  import_cmd->callback([&] { run = [&] { return CmdImport(g, args.import); }; });
}

// ls, show and export.
void AddReadCommands(CLI::App& app, Globals& g, CoreArgs& args, std::function<int()>& run) {
  auto* ls = app.add_subcommand("ls", "show the group tree with clip counts, frames, duration");
  ls->add_option("group", args.ls_group, "show only this group and below");
  ls->add_flag("--clips", args.ls_clips, "list the clips in each group too");
  AddJsonFlag(*ls, g.json);
  ls->callback([&] { run = [&] { return CmdLs(g, args.ls_group, args.ls_clips); }; });

  auto* show = app.add_subcommand("show", "show one clip: skeleton, frames, group, tags, source");
  show->add_option("clip", args.show_name, "clip name or #id")->required();
  AddJsonFlag(*show, g.json);
  show->callback([&] { run = [&] { return CmdShow(g, args.show_name); }; });

  auto* exp = app.add_subcommand("export", "write clips to a file (BVH, glTF/GLB, CSV or JSON)");
  exp->add_option("clips", args.export_args.clips,
                  "clip names or #ids (several only for glb/gltf: one animation each)");
  exp->add_option("--group", args.export_args.group,
                  "export every clip in this group and below (/ for all) into one glb/gltf");
  exp->add_option("--format", args.export_args.format,
                  "bvh, glb, gltf, csv or json (default: from the -o extension, else bvh)")
      ->check(CLI::IsMember({"bvh", "glb", "gltf", "csv", "json"}));
  exp->add_option("-o,--output", args.export_args.output,
                  "output file, - for standard output (default: CLIP or GROUP with the format's "
                  "extension)");
  exp->add_option("--rotation-order", args.export_args.order,
                  "BVH rotation channel order, CSV angle column order (default ZXY)");
  exp->add_option("--scale", args.export_args.scale,
                  "BVH: metres per written unit (default: the units it was imported in)")
      ->check(CLI::PositiveNumber);
  exp->add_option(
      "--mesh", args.export_args.mesh,
      "glTF body: mannequin (default), none, or a mesh file (.obj .ply .off .stl) in the "
      "skeleton's rest pose, bound to the skeleton automatically");
  exp->add_option("--interpolation", args.export_args.interpolation,
                  "glTF samplers: linear or step")
      ->check(CLI::IsMember({"linear", "step"}));
  exp->add_option("--layout", args.export_args.layout,
                  "CSV: long (a row per joint per frame) or wide (a row per frame)")
      ->check(CLI::IsMember({"long", "wide"}));
  exp->add_flag("--external-buffers", args.export_args.external_buffers,
                "gltf: write the buffer as FILE.bin beside -o FILE.gltf (default: embedded)");
  exp->callback([&] { run = [&] { return CmdExport(g, args.export_args); }; });
}

// mv, rm and tag.
void AddEditCommands(CLI::App& app, Globals& g, CoreArgs& args, std::function<int()>& run) {
  auto* mv = app.add_subcommand("mv", "move a clip to another group (and optionally rename it)");
  mv->add_option("clip", args.mv_name, "clip name or #id")->required();
  mv->add_option("group", args.mv_group, "destination group ('' or / for the top level)")
      ->required();
  mv->add_option("--rename", args.mv_rename, "new clip name");
  mv->callback(
      [&] { run = [&] { return CmdMv(g, args.mv_name, args.mv_group, args.mv_rename); }; });

  auto* rm = app.add_subcommand("rm", "remove clips (all or none), or an empty group");
  rm->add_option("clips", args.rm_names, "clip names or #ids");
  rm->add_option("--group", args.rm_group, "remove this empty group instead");
  rm->callback([&] { run = [&] { return CmdRm(g, args.rm_names, args.rm_group); }; });

  auto* tag = app.add_subcommand("tag", "set or remove a clip's tags");
  tag->add_option("clip", args.tag_name, "clip name or #id")->required();
  tag->add_option("tags", args.tag_set, "key=value tags to set");
  tag->add_option("--remove", args.tag_remove, "tag keys to remove (repeatable)");
  tag->callback(
      [&] { run = [&] { return CmdTag(g, args.tag_name, args.tag_set, args.tag_remove); }; });
}

// check and repair.
void AddCheckCommands(CLI::App& app, Globals& g, std::function<int()>& run) {
  auto* check = app.add_subcommand("check", "check SQLite integrity and the library's invariants");
  AddJsonFlag(*check, g.json);
  check->callback([&] { run = [&] { return CmdCheck(g); }; });

  auto* repair = app.add_subcommand(
      "repair", "make stored text that is not valid UTF-8 valid (its bytes read as Latin-1)");
  AddJsonFlag(*repair, g.json);
  repair->callback([&] { run = [&] { return CmdRepair(g); }; });
}

}  // namespace

int RunCli(int argc, char** argv, const std::vector<CommandGroup>& more) {
  CLI::App app{"motionkb: a knowledge base of human motion (skeletons, clips, motion groups)",
               "motionkb"};
  app.require_subcommand(1);
  app.fallthrough();
  Globals g;
  AddLibraryOption(app, g.library);
  std::function<int()> run;
  CoreArgs core;
  AddStoreCommands(app, g, core, run);
  AddReadCommands(app, g, core, run);
  AddEditCommands(app, g, core, run);
  AddCheckCommands(app, g, run);
  AddBenchFrontDoor(app, g.library, run);
  std::vector<std::shared_ptr<void>> groups;
  groups.reserve(more.size() + 6);
  for (const CommandGroup& add : more) groups.push_back(add(app, g.library, run));
  groups.push_back(AddAnalysisCommands(app, g.library, g.json, run));
  groups.push_back(AddAuthoringCommands(app, g.library, g.json, run));
  groups.push_back(AddLocomotionCommands(app, g.library, g.json, run));
  groups.push_back(AddBlendCommands(app, g.library, g.json, run));
  groups.push_back(AddSkeletonCommands(app, g.library, g.json, run));
  groups.push_back(AddPlanCommand(app, g.library, g.json, run));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  return run ? run() : kExitUsage;
}

}  // namespace motionkb
