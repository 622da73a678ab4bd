// Crash tests: the real `motionkb import` and `motionkb serve` killed with SIGKILL at random
// points. Afterwards `check` passes, every clip committed before is bit-identical, an
// interrupted import run is all or nothing (the library equals either the state before the run
// or the state after an uninterrupted run of it), every upload answered 201 survived with the
// frames that were sent, and no clip exists that was neither answered 201 nor in flight.
//
// The fault point is drawn from a seeded RNG and measured in progress, not in wall time, so
// trials spread over the whole run on a fast or a slow machine: an import is killed after its
// K-th "ok" line on standard error plus a fraction of the gap to the next one (the gaps come
// from an uninterrupted calibration run), or once its WAL has grown to B bytes; the service is
// killed after its M-th answered upload plus a fraction of the mean gap between answers (2 to
// 4 clients POST /v1/clips; in half the trials one of them POSTs /v1/import with three files,
// one transaction per request, so those files are all stored or none).
//
// MOTIONKB_CRASH_TRIALS: trials per test (default 12 for import and 12 for serve, 10 and 10
// under the sanitizers); MOTIONKB_CRASH_SEED: the base seed (default random; printed). Trial
// i runs with seed base + i, so MOTIONKB_CRASH_SEED=<a trial's seed> MOTIONKB_CRASH_TRIALS=1
// replays that trial's fault point (in progress terms; the exact instruction is up to the OS).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "api/service/auth.h"
#include "base/content_hash.h"
#include "db/frame_blob.h"
#include "db/library.h"
#include "exporters/bvh_writer.h"
#include "importers/bvh_reader.h"
#include "tests/support/service_support.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ServerProcess;
using testing::TempDir;
using Clock = std::chrono::steady_clock;

#if defined(__SANITIZE_ADDRESS__)
constexpr int kDefaultTrials = 10;
#else
constexpr int kDefaultTrials = 12;
#endif

int TrialCount() {
  const char* text = std::getenv("MOTIONKB_CRASH_TRIALS");
  if (text == nullptr || *text == '\0') return kDefaultTrials;
  return std::max(1, std::atoi(text));
}

// The base seed: $MOTIONKB_CRASH_SEED, else a random one. Printed by the caller.
uint64_t BaseSeed() {
  const char* text = std::getenv("MOTIONKB_CRASH_SEED");
  if (text != nullptr && *text != '\0') return std::strtoull(text, nullptr, 10);
  std::random_device device;
  return (static_cast<uint64_t>(device()) << 20) ^ device();
}

double Seconds(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

// A synthetic walk (tests/synthetic_gait.h) as BVH text: real analysis work on import.
std::string GaitBvh(double speed, double seconds, double turn_rate) {
  testing::GaitSpec spec;
  spec.speed = speed;
  spec.seconds = seconds;
  spec.turn_rate = turn_rate;
  spec.fps = 60.0;
  const testing::SyntheticGait gait = testing::MakeGait(spec);
  std::string text;
  const Status written = WriteBvh(gait.skeleton, gait.clip, {}, text);
  EXPECT_TRUE(written.ok()) << written.ToString();
  return text;
}

// The frames BLOB the library must hold for a clip read from `bvh`: the reader's frames,
// encoded as the library encodes them (docs/frame-blob.md).
std::vector<uint8_t> ExpectedBlob(const std::string& bvh, const std::string& label) {
  BvhReader reader;
  auto motion = reader.Parse(bvh, label);
  EXPECT_TRUE(motion.ok()) << motion.status().ToString();
  std::vector<uint8_t> blob;
  if (motion.ok()) EncodeFrameBlob(motion->clip, blob);
  return blob;
}

Result<std::unique_ptr<Library>> OpenExisting(const std::string& path) {
  OpenOptions options;
  options.create_if_missing = false;
  options.read_only = true;
  return Library::Open(path, options);
}

// One clip's stored state as text: everything but its timestamps, frames BLOB included.
std::string ClipFingerprint(Library& library, const ClipInfo& c) {
  std::ostringstream out;
  out << "clip #" << c.id << " " << c.name << " | " << c.group << " | skeleton " << c.skeleton_id
      << " | " << c.joint_count << " joints | " << c.frame_count << " frames | fps " << c.fps
      << " | " << c.description << " | " << c.source_file << " | " << c.content_hash;
  for (const auto& [k, v] : c.tags) out << " | " << k << "=" << v;
  auto revision = library.CurrentRevision(c.id);
  out << " | revision "
      << (revision.ok() ? std::to_string(*revision) : revision.status().ToString());
  auto revisions = library.ListRevisions(c.id);
  out << " of " << (revisions.ok() ? revisions->size() : 0);
  auto analysis = library.GetClipAnalysis(c.id);
  out << " | analysis "
      << (analysis.ok() ? std::to_string(analysis->frame_count) + " frames, " +
                              std::to_string(analysis->step_count) + " steps"
                        : analysis.status().ToString());
  std::vector<uint8_t> blob;
  const Status read = library.ReadFrameBlob(c.id, blob);
  out << " | blob " << (read.ok() ? std::to_string(blob.size()) + " bytes " : read.ToString())
      << ContentHash(std::string_view(reinterpret_cast<const char*>(blob.data()), blob.size()))
      << "\n";
  return out.str();
}

// The whole library as text: every clip (by id), skeleton and group, no timestamps. Two
// libraries with the same fingerprint hold the same clips, bit for bit.
std::string LibraryFingerprint(const std::string& path) {
  auto library = OpenExisting(path);
  if (!library.ok()) return "cannot open: " + library.status().ToString();
  std::string out;
  auto clips = (*library)->ListClips("");
  if (!clips.ok()) return "cannot list clips: " + clips.status().ToString();
  for (const ClipInfo& c : *clips) out += ClipFingerprint(**library, c);
  auto skeletons = (*library)->ListSkeletons();
  if (!skeletons.ok()) return out + "cannot list skeletons: " + skeletons.status().ToString();
  for (const SkeletonInfo& s : *skeletons) {
    out += "skeleton #" + std::to_string(s.id) + " " + s.name + " " +
           std::to_string(s.joint_count) + " joints, " + std::to_string(s.clip_count) + " clips\n";
  }
  std::function<void(const GroupNode&)> walk = [&](const GroupNode& g) {
    out += "group '" + g.path + "' " + std::to_string(g.clips) + " clips\n";
    for (const GroupNode& child : g.children) walk(child);
  };
  auto tree = (*library)->GroupTree("");
  if (tree.ok()) walk(*tree);
  return out;
}

// Stores `bvh` as clip `name` in `group` (as an earlier import would have).
void StoreClip(Library& library, const std::string& name, const std::string& group,
               const std::string& bvh) {
  BvhReader reader;
  auto motion = reader.Parse(bvh, name + ".bvh");
  ASSERT_TRUE(motion.ok()) << motion.status().ToString();
  auto skeleton = library.PutSkeleton(motion->skeleton);
  ASSERT_TRUE(skeleton.ok()) << skeleton.status().ToString();
  motion->clip.skeleton_id = *skeleton;
  motion->clip.name = name;
  motion->clip.group = group;
  motion->clip.content_hash = ContentHash(bvh);
  motion->clip.source_file = name + ".bvh";
  auto id = library.PutClip(motion->clip);
  ASSERT_TRUE(id.ok()) << id.status().ToString();
}

// The clips every trial's library starts with: a marked BVH and two walks in "kept".
void MakeBaseLibrary(const std::string& path, const std::vector<std::string>& kept) {
  auto library = Library::Open(path);
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  for (size_t i = 0; i < kept.size(); ++i) {
    StoreClip(**library, "kept-" + std::to_string(i), "kept", kept[i]);
  }
}

// ------------------------------------------------------------------ import

// Where a run was when it was killed.
enum class Phase { kBeforeFirstFile, kMidRun, kAfterLastFile, kCompleted };

const char* PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kBeforeFirstFile:
      return "before the first file";
    case Phase::kMidRun:
      return "between files";
    case Phase::kAfterLastFile:
      return "after the last file (commit)";
    case Phase::kCompleted:
      return "completed before the fault point";
  }
  return "?";
}

// When to kill: after `after_lines` "ok" lines plus `delay` seconds, or (when wal_bytes > 0)
// once the WAL holds that many bytes. Both unset: never (the calibration run).
struct KillPoint {
  int after_lines = -1;
  double delay = 0.0;
  int64_t wal_bytes = 0;
};

struct ImportRun {
  int exit_code = -1;  // -1 when killed
  bool killed = false;
  int lines = 0;                     // "ok" lines seen before the kill or the exit
  std::vector<double> line_seconds;  // when each appeared, from the start
  double exit_seconds = 0.0;         // when the process ended, from the start
  int64_t max_wal_bytes = 0;         // the largest WAL size seen
  std::string stderr_text;
};

int64_t FileSize(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<int64_t>(st.st_size) : 0;
}

// Runs `motionkb ARGS` with standard error on a pipe, watching its "ok" lines and the WAL of
// `library`, and kills it with SIGKILL at `kill`.
ImportRun RunImport(const std::vector<std::string>& args, const std::string& library,
                    const KillPoint& kill) {
  ImportRun run;
  int err[2];
  if (::pipe(err) != 0) return run;
  std::vector<std::string> argv_text{testing::MotionkbBinary()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(argv_text.size() + 1);
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto started = Clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, STDIN_FILENO);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(err[1], STDERR_FILENO);
    ::close(err[0]);
    ::close(err[1]);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  ::close(err[1]);
  ::fcntl(err[0], F_SETFL, O_NONBLOCK);
  const std::string wal = library + "-wal";
  std::string pending;
  bool eof = false;
  int status = 0;
  Clock::time_point last_line = started;
  while (true) {
    const int64_t wal_size = FileSize(wal);
    run.max_wal_bytes = std::max(run.max_wal_bytes, wal_size);
    if (!run.killed) {
      const bool by_lines = kill.after_lines >= 0 && run.lines >= kill.after_lines &&
                            Seconds(last_line, Clock::now()) >= kill.delay;
      const bool by_wal = kill.wal_bytes > 0 && wal_size >= kill.wal_bytes;
      if (by_lines || by_wal) {
        ::kill(pid, SIGKILL);
        run.killed = true;
      }
    }
    if (!eof) {
      // A short wait: the kill point is checked between waits, so it lands within ~0.2 ms.
      pollfd p{err[0], POLLIN, 0};
      const timespec wait{0, 200'000};
      ::ppoll(&p, 1, &wait, nullptr);
      char buffer[4096];
      while (true) {
        const ssize_t n = ::read(err[0], buffer, sizeof buffer);
        if (n == 0) eof = true;
        if (n <= 0) break;
        pending.append(buffer, static_cast<size_t>(n));
      }
      size_t newline;
      while ((newline = pending.find('\n')) != std::string::npos) {
        const std::string line = pending.substr(0, newline);
        pending.erase(0, newline + 1);
        run.stderr_text += line + "\n";
        if (line.rfind("ok ", 0) == 0 && !run.killed) {
          ++run.lines;
          last_line = Clock::now();
          run.line_seconds.push_back(Seconds(started, last_line));
        }
      }
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
  }
  run.exit_seconds = Seconds(started, Clock::now());
  ::close(err[0]);
  if (WIFEXITED(status)) {
    run.exit_code = WEXITSTATUS(status);
    run.killed = false;  // it finished before the signal landed
  }
  return run;
}

// One kind of import run: a folder of files imported into the base library.
struct ImportScenario {
  std::string name;
  std::vector<std::string> args;  // after `import --library LIB`
  std::string before;             // the base library's fingerprint
  std::string after;              // after an uninterrupted run
  // After a second uninterrupted run: `after` again for new clips, but a --replace run
  // stores its clips anew (new ids) even when their content is unchanged.
  std::string after_twice;
  int files = 0;
  std::vector<double> gaps;   // calibration: seconds from line k (0: the start) to k + 1
  int64_t max_wal_bytes = 0;  // calibration: the WAL's largest size
};

class CrashTest : public ::testing::Test {
 protected:
  TempDir temp_;
};

TEST_F(CrashTest, ImportKilledAtRandomPointsIsAllOrNothing) {
  const int trials = TrialCount();
  const uint64_t seed = BaseSeed();
  std::printf(
      "crash test seed %llu, %d import trials (MOTIONKB_CRASH_SEED, "
      "MOTIONKB_CRASH_TRIALS)\n",
      static_cast<unsigned long long>(seed), trials);
  RecordProperty("seed", std::to_string(seed));

  // The base library's clips; the runs' files: eight walks of 12 s at 60 fps (721 frames each,
  // the analysis finds their steps), and for the replacing run new motion for two kept clips.
  const std::vector<std::string> kept = {testing::MarkedBvh(40, 1.0), GaitBvh(1.0, 4.0, 0.0),
                                         GaitBvh(1.5, 5.0, 0.2)};
  const std::string base = temp_.File("base.mkb");
  MakeBaseLibrary(base, kept);
  const fs::path files = temp_.path() / "files";
  const fs::path replacing = temp_.path() / "replacing";
  fs::create_directories(files);
  fs::create_directories(replacing);
  std::map<std::string, std::string> file_text;  // stem -> bytes
  for (int i = 0; i < 8; ++i) {
    const std::string stem = "walk-" + std::to_string(i);
    file_text[stem] = GaitBvh(0.8 + 0.1 * i, 12.0, 0.05 * (i % 3 - 1));
    std::ofstream(files / (stem + ".bvh"), std::ios::binary) << file_text[stem];
    if (i < 4) std::ofstream(replacing / (stem + ".bvh"), std::ios::binary) << file_text[stem];
  }
  // The replacing run stores kept-1 and kept-2 again with other motion, in group "kept".
  std::ofstream(replacing / "kept-1.bvh", std::ios::binary) << GaitBvh(1.2, 12.0, -0.1);
  std::ofstream(replacing / "kept-2.bvh", std::ios::binary) << GaitBvh(1.7, 12.0, 0.1);

  std::vector<ImportScenario> scenarios(2);
  scenarios[0].name = "new clips";
  scenarios[0].args = {"--group", "run", files.string()};
  scenarios[1].name = "replacing kept clips";
  scenarios[1].args = {"--group", "kept", "--replace", replacing.string()};
  const std::string before = LibraryFingerprint(base);
  for (ImportScenario& s : scenarios) {
    // Calibration: the run uninterrupted, on a copy of the base library.
    const std::string lib = temp_.File("calibration-" + std::to_string(&s - scenarios.data()));
    fs::copy_file(base, lib);
    std::vector<std::string> args{"import", "--library", lib};
    args.insert(args.end(), s.args.begin(), s.args.end());
    const ImportRun run = RunImport(args, lib, {});
    ASSERT_EQ(run.exit_code, 0) << s.name << ": " << run.stderr_text;
    s.before = before;
    s.after = LibraryFingerprint(lib);
    ASSERT_NE(s.after, s.before) << s.name;
    s.files = run.lines;
    double previous = 0.0;
    for (double t : run.line_seconds) {
      s.gaps.push_back(t - previous);
      previous = t;
    }
    s.gaps.push_back(run.exit_seconds - previous);
    s.max_wal_bytes = run.max_wal_bytes;
    const ImportRun twice = RunImport(args, lib, {});
    ASSERT_EQ(twice.exit_code, 0) << s.name << ": " << twice.stderr_text;
    s.after_twice = LibraryFingerprint(lib);
    std::printf("calibration '%s': %d files in %.3f s, WAL up to %lld bytes\n", s.name.c_str(),
                s.files, run.exit_seconds, static_cast<long long>(s.max_wal_bytes));
    // The run's clips hold exactly the frames of their files (so "equal to the uninterrupted
    // run" below means "the files' frames, bit for bit").
    auto library = OpenExisting(lib);
    ASSERT_TRUE(library.ok());
    for (const auto& entry : fs::directory_iterator(args.back())) {
      const std::string stem = entry.path().stem().string();
      auto info = (*library)->FindClip(stem);
      ASSERT_TRUE(info.ok()) << stem << ": " << info.status().ToString();
      std::vector<uint8_t> blob;
      ASSERT_TRUE((*library)->ReadFrameBlob(info->id, blob).ok());
      const std::string text = testing::ReadFile(entry.path().string());
      EXPECT_EQ(blob, ExpectedBlob(text, stem + ".bvh")) << stem;
      EXPECT_EQ(info->content_hash, ContentHash(text)) << stem;
    }
  }

  std::map<std::string, int> phases;
  int committed = 0, nothing = 0, killed = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const uint64_t trial_seed = seed + static_cast<uint64_t>(trial);
    std::mt19937_64 rng(trial_seed);
    const ImportScenario& s = scenarios[rng() % scenarios.size()];
    KillPoint point;
    std::string how;
    if (rng() % 4 == 0 && s.max_wal_bytes > 0) {
      point.wal_bytes = 1 + static_cast<int64_t>(rng() % static_cast<uint64_t>(s.max_wal_bytes));
      how = "WAL at " + std::to_string(point.wal_bytes) + " bytes";
    } else {
      point.after_lines = static_cast<int>(rng() % (s.gaps.size()));
      point.delay = std::uniform_real_distribution<double>(0.0, 1.0)(rng) *
                    s.gaps[static_cast<size_t>(point.after_lines)];
      how = "line " + std::to_string(point.after_lines) + " + " +
            std::to_string(point.delay * 1e3) + " ms";
    }
    SCOPED_TRACE("import trial " + std::to_string(trial) + " seed " + std::to_string(trial_seed) +
                 " (" + s.name + ", kill at " + how + ")");
    const std::string lib = temp_.File("trial-" + std::to_string(trial) + ".mkb");
    fs::copy_file(base, lib);
    std::vector<std::string> args{"import", "--library", lib};
    args.insert(args.end(), s.args.begin(), s.args.end());
    const ImportRun run = RunImport(args, lib, point);
    Phase phase = Phase::kCompleted;
    if (run.killed) {
      ++killed;
      phase = run.lines == 0        ? Phase::kBeforeFirstFile
              : run.lines < s.files ? Phase::kMidRun
                                    : Phase::kAfterLastFile;
    } else {
      EXPECT_EQ(run.exit_code, 0) << run.stderr_text;
    }
    ++phases[PhaseName(phase)];

    // `check` passes, and the library is the state before the run or after the whole run.
    const testing::Process check = testing::RunMotionkb({"check", "--library", lib}, temp_);
    EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
    const std::string now = LibraryFingerprint(lib);
    if (now == s.after) {
      ++committed;
    } else if (now == s.before) {
      ++nothing;
    } else {
      ADD_FAILURE() << "the library is neither the state before the run nor after it; "
                    << "killed " << PhaseName(phase) << " after " << run.lines
                    << " files.\nbefore:\n"
                    << s.before << "after:\n"
                    << s.after << "found:\n"
                    << now;
    }
    if (run.killed && run.lines < s.files) {
      EXPECT_EQ(now, s.before) << "a run killed before its last file committed something";
    }
    // Every fourth trial: the same run again completes, as if uninterrupted (the library is
    // not left locked or wedged).
    if (trial % 4 == 0) {
      const testing::Process again = testing::RunMotionkb(args, temp_);
      EXPECT_EQ(again.exit_code, 0) << again.out << again.err;
      EXPECT_EQ(LibraryFingerprint(lib), now == s.after ? s.after_twice : s.after)
          << "the run again after the crash";
    }
    fs::remove(lib);
    fs::remove(lib + "-wal");
    fs::remove(lib + "-shm");
    if (HasFatalFailure()) return;
  }
  std::string spread;
  for (const auto& [phase, n] : phases) spread += " " + std::to_string(n) + " " + phase + ";";
  std::printf("%d import trials: %d killed, %d committed the whole run, %d nothing;%s\n", trials,
              killed, committed, nothing, spread.c_str());
  // A suite whose kills all came too late would prove nothing.
  EXPECT_GT(killed, 0) << "no trial was killed before its run ended";
}

// ------------------------------------------------------------------ serve

// One upload: what was sent and what came back.
// One upload: what was sent and what came back. A file of a POST /v1/import request has the
// request's `batch` number (-1 for POST /v1/clips) and its status.
struct Upload {
  std::string name;
  std::string group;
  size_t body = 0;  // index into the bodies
  int status = 0;   // 0: no answer (in flight when the server died)
  int64_t id = 0;   // from a 201
  int batch = -1;
};

// The answer a stored upload needs: 201 for a clip, 200 for an import.
bool Succeeded(const Upload& u) { return u.status == (u.batch < 0 ? 201 : 200); }

TEST_F(CrashTest, ServeKilledDuringUploadsKeepsEvery201) {
  const int trials = TrialCount();
  const uint64_t seed = BaseSeed() ^ 0x5e17e;
  std::printf(
      "crash test seed %llu, %d serve trials (MOTIONKB_CRASH_SEED, "
      "MOTIONKB_CRASH_TRIALS)\n",
      static_cast<unsigned long long>(seed), trials);
  RecordProperty("seed", std::to_string(seed));

  const std::vector<std::string> kept = {testing::MarkedBvh(40, 1.0), GaitBvh(1.0, 4.0, 0.0),
                                         GaitBvh(1.5, 5.0, 0.2)};
  // Upload bodies: walks of 1 to 8 s (61 to 481 frames) and a small marked clip.
  std::vector<std::string> bodies;
  bodies.reserve(7);
  for (int i = 0; i < 6; ++i) bodies.push_back(GaitBvh(0.9 + 0.15 * i, 1.0 + 1.4 * i, 0.0));
  bodies.push_back(testing::MarkedBvh(12, 7.0));
  std::vector<std::vector<uint8_t>> expected_blobs;
  std::vector<std::string> expected_hashes;
  for (size_t i = 0; i < bodies.size(); ++i) {
    expected_blobs.push_back(ExpectedBlob(bodies[i], "body.bvh"));
    expected_hashes.push_back(ContentHash(bodies[i]));
  }

  int answered_201 = 0, imported_200 = 0, in_flight = 0, in_flight_committed = 0;
  int other_answers = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const uint64_t trial_seed = seed + static_cast<uint64_t>(trial);
    std::mt19937_64 rng(trial_seed);
    const int threads = 2 + static_cast<int>(rng() % 3);
    // In half the trials the first client imports three files per request instead.
    const bool importer = rng() % 2 == 0;
    const int kill_after = static_cast<int>(rng() % 25);
    const double fraction = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    SCOPED_TRACE("serve trial " + std::to_string(trial) + " seed " + std::to_string(trial_seed) +
                 " (" + std::to_string(threads) + " clients, kill after answer " +
                 std::to_string(kill_after) + " + " + std::to_string(fraction) + " of a gap" +
                 (importer ? ", client 0 imports" : "") + ")");

    const std::string lib = temp_.File("serve-" + std::to_string(trial) + ".mkb");
    std::string token, admin;
    {
      MakeBaseLibrary(lib, kept);
      if (HasFatalFailure()) return;
      auto library = Library::Open(lib);
      ASSERT_TRUE(library.ok());
      auto made = NewToken();
      ASSERT_TRUE(made.ok());
      token = *made;
      ASSERT_TRUE((*library)->AddToken("crash-author", "author", HashToken(token)).ok());
      auto made_admin = NewToken();
      ASSERT_TRUE(made_admin.ok());
      admin = *made_admin;
      ASSERT_TRUE((*library)->AddToken("crash-admin", "admin", HashToken(admin)).ok());
    }
    std::map<std::string, std::string> before;  // name -> fingerprint
    {
      auto library = OpenExisting(lib);
      ASSERT_TRUE(library.ok());
      auto clips = (*library)->ListClips("");
      ASSERT_TRUE(clips.ok());
      for (const ClipInfo& c : *clips) before[c.name] = ClipFingerprint(**library, c);
    }

    ServerProcess server;
    std::string error;
    ASSERT_TRUE(server.Start(lib, {"--access-log", "off"}, &error)) << error;
    const httplib::Headers auth = {{"Authorization", "Bearer " + token}};
    const httplib::Headers admin_auth = {{"Authorization", "Bearer " + admin}};

    std::mutex mutex;
    std::condition_variable answered_cv;
    int answered = 0;
    std::vector<Clock::time_point> answer_times;
    std::atomic<bool> stop{false};
    std::vector<std::vector<Upload>> uploads(static_cast<size_t>(threads));
    std::vector<std::thread> clients;
    clients.reserve(static_cast<size_t>(threads));
    for (int t = 0; t < threads; ++t) {
      clients.emplace_back([&, t, thread_seed = rng()] {
        std::mt19937_64 pick(thread_seed);
        auto client = server.Client();
        std::vector<Upload>& mine = uploads[static_cast<size_t>(t)];
        for (int i = 0; !stop; ++i) {
          size_t first = 0;
          // Records what is sent (before sending it), then sends it.
          auto send = [&]() -> httplib::Result {
            if (t != 0 || !importer) {
              Upload u;
              u.name = "up-" + std::to_string(t) + "-" + std::to_string(i);
              u.group = "uploads/c" + std::to_string(t);
              u.body = pick() % bodies.size();
              {
                std::lock_guard lock(mutex);
                first = mine.size();
                mine.push_back(u);
              }
              return client->Post("/v1/clips?name=" + u.name + "&group=" + u.group, auth,
                                  bodies[u.body], "application/x-bvh");
            }
            // Three files in one POST /v1/import: one transaction, so all or none.
            httplib::MultipartFormDataItems items;
            {
              std::lock_guard lock(mutex);
              first = mine.size();
              for (int k = 0; k < 3; ++k) {
                Upload u;
                u.name = "imp-" + std::to_string(i) + "-" + std::to_string(k);
                u.group = "imports";
                u.body = pick() % bodies.size();
                u.batch = i;
                mine.push_back(u);
                items.push_back({"file", bodies[u.body], u.name + ".bvh", "application/x-bvh"});
              }
            }
            return client->Post("/v1/import?group=imports", admin_auth, items);
          };
          const httplib::Result res = send();
          if (!res) break;  // the server is gone: these uploads stay "in flight"
          std::lock_guard lock(mutex);
          for (size_t k = first; k < mine.size(); ++k) {
            Upload& done = mine[k];
            done.status = res->status;
            if (res->status == 201) {
              auto body = json::parse(res->body, nullptr, false);
              done.id = body.is_object() && body.contains("id") ? body["id"].get<int64_t>() : -1;
            }
          }
          ++answered;
          answer_times.push_back(Clock::now());
          answered_cv.notify_all();
        }
      });
    }
    // The fault point: the kill_after-th answer, then a fraction of the mean gap between
    // answers so far (of 5 ms before any).
    {
      std::unique_lock lock(mutex);
      const bool reached = answered_cv.wait_for(lock, std::chrono::seconds(60),
                                                [&] { return answered >= kill_after; });
      EXPECT_TRUE(reached) << "only " << answered << " uploads were answered in 60 s";
      double gap = 0.005;
      if (answer_times.size() >= 2) {
        gap = Seconds(answer_times.front(), answer_times.back()) /
              static_cast<double>(answer_times.size() - 1);
      }
      const auto at = (answer_times.empty() ? Clock::now() : answer_times.back()) +
                      std::chrono::duration_cast<Clock::duration>(
                          std::chrono::duration<double>(gap * fraction));
      lock.unlock();
      std::this_thread::sleep_until(at);  // the fault point, not a timing assertion
    }
    const pid_t pid = server.pid();
    EXPECT_EQ(server.Stop(SIGKILL), -1);
    stop = true;
    for (std::thread& c : clients) c.join();
    ASSERT_GT(pid, 0);

    // `check` passes on the library as the kill left it.
    const testing::Process check = testing::RunMotionkb({"check", "--library", lib}, temp_);
    EXPECT_EQ(check.exit_code, 0) << check.out << check.err;

    std::map<std::string, const Upload*> by_name;
    for (const auto& mine : uploads) {
      for (const Upload& u : mine) by_name[u.name] = &u;
    }
    {
      auto library = OpenExisting(lib);
      ASSERT_TRUE(library.ok()) << library.status().ToString();
      auto clips = (*library)->ListClips("");
      ASSERT_TRUE(clips.ok());
      std::set<std::string> present;
      for (const ClipInfo& c : *clips) {
        present.insert(c.name);
        if (before.count(c.name) != 0) {
          EXPECT_EQ(ClipFingerprint(**library, c), before[c.name]) << "a clip stored before";
          continue;
        }
        auto it = by_name.find(c.name);
        if (it == by_name.end()) {
          ADD_FAILURE() << "clip '" << c.name << "' is neither stored before nor uploaded";
          continue;
        }
        const Upload& u = *it->second;
        if (u.status != 0 && !Succeeded(u)) {
          ADD_FAILURE() << "clip '" << c.name << "' was answered " << u.status << " but is stored";
        }
        if (u.status == 201) {
          EXPECT_EQ(c.id, u.id) << c.name;
        }
        // Whole: the frames and the hash of what was sent, in its group, analysed.
        std::vector<uint8_t> blob;
        const Status read = (*library)->ReadFrameBlob(c.id, blob);
        EXPECT_TRUE(read.ok()) << c.name << ": " << read.ToString();
        EXPECT_EQ(blob, expected_blobs[u.body]) << c.name << ": not the frames sent";
        EXPECT_EQ(c.content_hash, expected_hashes[u.body]) << c.name;
        EXPECT_EQ(c.group, u.group) << c.name;
        EXPECT_TRUE((*library)->GetClipAnalysis(c.id).ok()) << c.name << ": no analysis";
      }
      for (const auto& [name, fingerprint] : before) {
        EXPECT_EQ(present.count(name), 1u) << "the clip '" << name << "' stored before is gone";
      }
      // Every answered upload or import is stored; one never answered is stored or not, and
      // an import's files all or none.
      std::map<int, std::pair<int, int>> batches;  // batch -> files stored, files sent
      for (const auto& [name, u] : by_name) {
        const bool stored = present.count(name) == 1;
        if (u->batch >= 0) {
          batches[u->batch].first += stored ? 1 : 0;
          batches[u->batch].second += 1;
        }
        if (Succeeded(*u)) {
          ++(u->batch < 0 ? answered_201 : imported_200);
          EXPECT_TRUE(stored) << "'" << name << "' was answered " << u->status << " (id " << u->id
                              << ") and is lost";
        } else if (u->status == 0) {
          ++in_flight;
          in_flight_committed += stored ? 1 : 0;
        } else {
          ++other_answers;
        }
      }
      for (const auto& [batch, files] : batches) {
        EXPECT_TRUE(files.first == 0 || files.first == files.second)
            << "import request " << batch << ": " << files.first << " of its " << files.second
            << " files are stored";
      }
    }

    // The service comes back on the same library and serves every 201 clip as it was sent,
    // and takes a new upload.
    ServerProcess again;
    ASSERT_TRUE(again.Start(lib, {"--access-log", "off"}, &error)) << error;
    auto client = again.Client();
    for (const auto& [name, u] : by_name) {
      if (!Succeeded(*u)) continue;
      auto res =
          client->Get("/v1/clips/" + (u->status == 201 ? std::to_string(u->id) : name), auth);
      ASSERT_TRUE(res) << name;
      ASSERT_EQ(res->status, 200) << name << ": " << res->body;
      const json clip = json::parse(res->body);
      EXPECT_EQ(clip["name"], name);
      EXPECT_EQ(clip["content_hash"], expected_hashes[u->body]) << name;
    }
    auto after =
        client->Post("/v1/clips?name=after-restart", auth, bodies.back(), "application/x-bvh");
    ASSERT_TRUE(after);
    EXPECT_EQ(after->status, 201) << after->body;
    client.reset();  // a kept-alive idle connection would hold the clean stop for its timeout
    EXPECT_EQ(again.Stop(SIGTERM), 0) << again.Stderr();
    if (HasFailure()) {
      std::printf("server stderr (trial %d):\n%s\n", trial, server.Stderr().c_str());
    }
    fs::remove(lib);
    fs::remove(lib + "-wal");
    fs::remove(lib + "-shm");
    if (HasFatalFailure()) return;
  }
  std::printf(
      "%d serve trials: %d uploads answered 201 and %d files of imports answered 200 (all "
      "kept), %d uploads or files in flight at the kill (%d of them committed), %d other "
      "answers\n",
      trials, answered_201, imported_200, in_flight, in_flight_committed, other_answers);
  EXPECT_GT(answered_201, 0) << "no upload was answered 201 in any trial";
}

}  // namespace
}  // namespace motionkb
