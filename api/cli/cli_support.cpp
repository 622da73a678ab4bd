#include "api/cli/cli_support.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "base/json_text.h"

namespace motionkb {

int Fail(const std::string& message) {
  std::fprintf(stderr, "motionkb: %s\n", message.c_str());
  return kExitFailure;
}

int Fail(const Status& status) { return Fail(status.message()); }

Result<std::unique_ptr<Library>> OpenExisting(const std::string& path, bool read_only) {
  OpenOptions options;
  options.create_if_missing = false;
  options.read_only = read_only;
  return Library::Open(path, options);
}

void AddLibraryOption(CLI::App& app, std::string& library) {
  library = "library.mkb";
  if (const char* env = std::getenv("MOTIONKB_LIBRARY"); env != nullptr && *env != '\0') {
    library = env;
  }
  app.add_option("--library", library,
                 "library file (default: $MOTIONKB_LIBRARY, else ./library.mkb)");
}

void PrintJson(const nlohmann::json& value) { std::cout << JsonText(value, 2) << '\n'; }

void AddJsonFlag(CLI::App& command, bool& json, const std::string& help) {
  command.add_flag("--json", json, help);
}

void AddClipOutputOptions(CLI::App& command, ClipOutput& output) {
  command.add_option("-o,--output", output.path,
                     "write the clip to FILE; the extension picks the format (.bvh, .json, "
                     ".glb, .gltf, .csv)");
  command.add_option("--save-as", output.save_as, "store the clip in the library under NAME");
  command.add_option("--group", output.group, "the stored clip's group (with --save-as)");
  command.add_flag("--replace", output.replace,
                   "--save-as replaces a stored clip of the same name");
}

}  // namespace motionkb
