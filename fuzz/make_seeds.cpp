// Writes the derived seeds of fuzz/corpus/ (fuzz/README.md, "Seeds"): for each short BVH file
// given, the same motion as a dense JSON clip, a .glb, a .gltf with an embedded buffer and CSV
// tables in both layouts, with the project's own writers. Not a fuzz target; built on demand:
//   cmake --build --preset fuzz --target motionkb_make_seeds
//   build/fuzz/fuzz/motionkb_make_seeds OUT_DIR SHORT.bvh...
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "exporters/csv_writer.h"
#include "exporters/gltf_writer.h"
#include "exporters/json_clip_writer.h"
#include "importers/bvh_reader.h"
#include "importers/csv_table.h"

namespace {

namespace fs = std::filesystem;
using namespace motionkb;

bool Write(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  return static_cast<bool>(out);
}

bool Fail(const std::string& what, const Status& status) {
  std::fprintf(stderr, "%s: %s\n", what.c_str(), status.message().c_str());
  return false;
}

bool MakeSeeds(const fs::path& out_dir, const std::string& bvh_path) {
  BvhReader reader;
  auto motion = reader.ReadFile(bvh_path);
  if (!motion.ok()) return Fail(bvh_path, motion.status());
  const Skeleton& skeleton = motion->skeleton;
  const Clip& clip = motion->clip;
  const std::string stem = fs::path(bvh_path).stem().string();
  std::string text;
  Status s = WriteJsonClip(skeleton, clip, {}, text);
  if (!s.ok() || !Write(out_dir / "json_clip" / (stem + ".json"), text)) return Fail(stem, s);
  text.clear();
  s = WriteJsonSkeleton(skeleton, text);
  if (!s.ok() || !Write(out_dir / "json_skeleton" / (stem + ".skeleton.json"), text)) {
    return Fail(stem, s);
  }
  GltfCharacter character;
  character.skeleton = &skeleton;
  character.clips = {&clip};
  for (GltfContainer container : {GltfContainer::kGlb, GltfContainer::kGltf}) {
    GltfExportOptions options;
    options.container = container;
    text.clear();
    s = WriteGltf({&character, 1}, options, text);
    const std::string name = stem + (container == GltfContainer::kGlb ? ".glb" : ".gltf");
    if (!s.ok() || !Write(out_dir / "gltf" / name, text)) return Fail(name, s);
  }
  for (CsvLayout layout : {CsvLayout::kLong, CsvLayout::kWide}) {
    CsvExportOptions options;
    options.layout = layout;
    text.clear();
    s = WriteCsvTable(skeleton, clip, options, text);
    const std::string name = stem + (layout == CsvLayout::kLong ? "_long.csv" : "_wide.csv");
    if (!s.ok() || !Write(out_dir / "csv" / name, text)) return Fail(name, s);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s OUT_DIR SHORT.bvh...\n", argv[0]);
    return 2;
  }
  const fs::path out_dir = argv[1];
  for (const char* target : {"json_clip", "json_skeleton", "gltf", "csv"}) {
    fs::create_directories(out_dir / target);
  }
  for (int i = 2; i < argc; ++i) {
    if (!MakeSeeds(out_dir, argv[i])) return 1;
  }
  return 0;
}
