#include "importers/gltf_document.h"
// The glTF reader: bytes to a tinygltf::Model (gltf_document.h).

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>

#include "base/file_bytes.h"

namespace motionkb::gltf_internal {
namespace {

namespace fs = std::filesystem;

// ----------------------------------------------------------------- file access for tinygltf

// External URIs resolve inside the glTF file's folder only.
struct FsContext {
  fs::path base;  // empty: refuse every external file
};

bool InsideBase(const std::string& path, const FsContext& context) {
  if (context.base.empty()) return false;
  std::error_code ec;
  const fs::path base = fs::weakly_canonical(context.base, ec);
  if (ec) return false;
  const fs::path target = fs::weakly_canonical(fs::path(path), ec);
  if (ec) return false;
  const auto [base_end, target_it] =
      std::mismatch(base.begin(), base.end(), target.begin(), target.end());
  return base_end == base.end() && target_it != target.end();
}

bool FileExistsInBase(const std::string& path, void* user) {
  const auto& context = *static_cast<const FsContext*>(user);
  std::error_code ec;
  return InsideBase(path, context) && fs::is_regular_file(path, ec);
}

std::string KeepPath(const std::string& path, void*) { return path; }

bool ReadFileInBase(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                    void* user) {
  const auto& context = *static_cast<const FsContext*>(user);
  if (!InsideBase(path, context)) {
    if (err) *err += "'" + path + "' is outside the glTF file's folder\n";
    return false;
  }
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok()) {
    if (err) *err += bytes.status().message() + "\n";
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}

bool RefuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "the glTF reader writes no files\n";
  return false;
}

// Images are not needed for motion: accept them without decoding.
bool SkipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;
}

uint32_t ReadU32(const char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;  // GLB is little endian, as are the machines motionkb builds for
}

// The GLB container's header and chunk table, checked before tinygltf sees the bytes.
std::string GlbHeaderProblem(std::string_view bytes) {
  if (bytes.size() < 12)
    return "GLB header is truncated (" + std::to_string(bytes.size()) + " bytes)";
  const uint32_t version = ReadU32(bytes.data() + 4);
  if (version != 2) return "GLB version " + std::to_string(version) + " (motionkb reads version 2)";
  const uint64_t length = ReadU32(bytes.data() + 8);
  if (length != bytes.size()) {
    return "GLB header says " + std::to_string(length) + " bytes but the file has " +
           std::to_string(bytes.size()) + (length > bytes.size() ? " (truncated)" : "");
  }
  if (bytes.size() < 20) return "GLB file has no JSON chunk";
  const uint64_t json_length = ReadU32(bytes.data() + 12);
  if (ReadU32(bytes.data() + 16) != 0x4E4F534Au) return "GLB's first chunk is not JSON";
  if (20 + json_length > bytes.size()) {
    return "GLB JSON chunk of " + std::to_string(json_length) +
           " bytes runs past the end of the file";
  }
  uint64_t at = 20 + json_length;
  if (at == bytes.size()) return "";
  if (at + 8 > bytes.size()) return "GLB chunk header after the JSON chunk is truncated";
  const uint64_t bin_length = ReadU32(bytes.data() + at);
  if (ReadU32(bytes.data() + at + 4) != 0x004E4942u) return "GLB's second chunk is not BIN";
  if (at + 8 + bin_length > bytes.size()) {
    return "GLB BIN chunk of " + std::to_string(bin_length) +
           " bytes runs past the end of the file";
  }
  return "";
}

std::string FirstLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

}  // namespace

Status LoadModel(std::string_view bytes, const std::string& label, const std::string& base_dir,
                 Model& model) {
  if (bytes.size() > std::numeric_limits<uint32_t>::max()) {
    return Status::InvalidArgument(label + ": glTF files of 4 GiB or more are not supported");
  }
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (binary) {
    const std::string problem = GlbHeaderProblem(bytes);
    if (!problem.empty()) return Status::InvalidArgument(label + ": " + problem);
  }
  FsContext context{base_dir.empty() ? fs::path() : fs::path(base_dir)};
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(SkipImage, nullptr);
  loader.SetFsCallbacks({FileExistsInBase, KeepPath, ReadFileInBase, RefuseWrite, &context});
  std::string error, warning;
  bool loaded = false;
  try {
    if (binary) {
      loaded = loader.LoadBinaryFromMemory(&model, &error, &warning,
                                           reinterpret_cast<const unsigned char*>(bytes.data()),
                                           static_cast<unsigned int>(bytes.size()), base_dir);
    } else {
      loaded = loader.LoadASCIIFromString(&model, &error, &warning, bytes.data(),
                                          static_cast<unsigned int>(bytes.size()), base_dir);
    }
  } catch (const std::exception& e) {
    return Status::InvalidArgument(label + ": not a readable glTF file (" + e.what() + ")");
  }
  if (!loaded) {
    return Status::InvalidArgument(
        label + ": not a readable glTF file: " + FirstLine(error.empty() ? warning : error));
  }
  return Status::Ok();
}

}  // namespace motionkb::gltf_internal
