#include "tests/test_support.h"

#include <unistd.h>

#include <fstream>
#include <random>
#include <stdexcept>

namespace motionkb::testing {

namespace fs = std::filesystem;

TempDir::TempDir() {
  std::random_device device;
  for (int attempt = 0; attempt < 100; ++attempt) {
    fs::path candidate =
        fs::temp_directory_path() /
        ("motionkb-test-" + std::to_string(::getpid()) + "-" + std::to_string(device()));
    if (fs::create_directory(candidate)) {
      path_ = candidate;
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string TempDir::Write(const std::string& name, const std::string& text) const {
  const std::string path = File(name);
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

std::optional<fs::path> MocapDir() {
  const char* env = std::getenv("MOTIONKB_MOCAP_DIR");
  fs::path dir =
      env != nullptr && *env != '\0' ? fs::path(env) : SourceDir() / ".." / "shared" / "mocap";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return std::nullopt;
  return dir;
}

std::optional<fs::path> BandaiDir() {
  auto mocap = MocapDir();
  if (!mocap) return std::nullopt;
  fs::path dir = *mocap / "bandai-namco-1";
  std::error_code ec;
  if (!fs::exists(dir / "dataset-1_walk_normal_001.bvh", ec)) return std::nullopt;
  return dir;
}

std::string MocapSkipMessage() {
  return "the Bandai motion-capture set is not here: set MOTIONKB_MOCAP_DIR to the folder that "
         "holds bandai-namco-1/ (default ../shared/mocap beside the repository)";
}

std::string MotionkbBinary() { return MOTIONKB_BINARY; }

fs::path SourceDir() { return MOTIONKB_SOURCE_DIR; }

}  // namespace motionkb::testing
