#include "api/cli/cli_skeleton.h"

#include <CLI/CLI.hpp>
#include <cstdio>

#include "api/cli/cli_support.h"
#include "app/manage_skeletons.h"
#include "db/library.h"

namespace motionkb {

struct SkeletonCommands {
  std::string target;
  std::string name;
};

namespace {

int CmdSkeletonLs(const std::string& library_path, bool as_json) {
  auto library = OpenExisting(library_path, true);
  if (!library.ok()) return Fail(library.status());
  auto skeletons = (*library)->ListSkeletons();
  if (!skeletons.ok()) return Fail(skeletons.status());
  if (as_json) {
    PrintJson(SkeletonListJson(*skeletons));
    return 0;
  }
  std::printf("%6s  %-32s %6s %10s %7s\n", "id", "name", "joints", "unit (m)", "clips");
  for (const SkeletonInfo& info : *skeletons) {
    std::printf("%6s  %-32s %6d %10g %7lld\n", ("#" + std::to_string(info.id)).c_str(),
                info.name.c_str(), info.joint_count, static_cast<double>(info.unit_scale),
                static_cast<long long>(info.clip_count));
  }
  return 0;
}

int CmdSkeletonRename(const std::string& library_path, bool as_json, const std::string& target,
                      const std::string& name) {
  auto library = OpenExisting(library_path, false);
  if (!library.ok()) return Fail(library.status());
  auto id = FindSkeleton(**library, target);
  if (!id.ok()) return Fail(id.status());
  auto renamed = RenameSkeleton(**library, *id, name);
  if (!renamed.ok()) return Fail(renamed.status());
  if (as_json) {
    PrintJson(SkeletonRenamedJson(*renamed));
  } else {
    std::printf("skeleton #%lld '%s' renamed '%s'\n", static_cast<long long>(*id),
                renamed->previous_name.c_str(), name.c_str());
  }
  return 0;
}

}  // namespace

std::shared_ptr<SkeletonCommands> AddSkeletonCommands(CLI::App& app, const std::string& library,
                                                      bool& json, std::function<int()>& run) {
  auto a = std::make_shared<SkeletonCommands>();
  auto* skeleton = app.add_subcommand("skeleton", "list and rename the stored skeletons");
  skeleton->require_subcommand(1);
  auto* ls = skeleton->add_subcommand("ls", "the stored skeletons: id, name, joints, unit, clips");
  AddJsonFlag(*ls, json);
  ls->callback([&run, &library, &json] {
    run = [&library, &json] { return CmdSkeletonLs(library, json); };
  });
  auto* rename = skeleton->add_subcommand(
      "rename", "rename a skeleton (names of skeletons are unique once given)");
  rename->add_option("skeleton", a->target, "skeleton #id or name, or a clip that uses it")
      ->required();
  rename->add_option("name", a->name, "the new name")->required();
  AddJsonFlag(*rename, json);
  rename->callback([&run, &library, &json, a = a.get()] {
    run = [&library, &json, a] { return CmdSkeletonRename(library, json, a->target, a->name); };
  });
  return a;
}

}  // namespace motionkb
