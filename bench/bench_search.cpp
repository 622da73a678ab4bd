#include "bench/bench_search.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "app/library_import.h"
#include "base/angles.h"
#include "base/json_text.h"
#include "base/statistics.h"
#include "db/clip_index.h"
#include "importers/bvh_reader.h"
#include "motion/forward_kinematics.h"
#include "motion/group_path.h"
#include "query/search.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

json Percentiles(std::vector<double> micros) {
  if (micros.empty()) return nullptr;
  std::sort(micros.begin(), micros.end());
  auto at = [&](double p) { return QuantileOfSorted(micros, p); };
  return {{"p50", at(0.50)}, {"p99", at(0.99)}, {"samples", micros.size()}};
}

// ------------------------------------------------------------------ synthetic library

struct SyntheticType {
  const char* group;
  GaitClass gait;
  float speed, speed_sd;  // m/s
  float direction_deg;    // travel relative to facing
  float cadence;          // steps/min; 0 for no gait cycles
};

const SyntheticType kTypes[] = {
    {"locomotion/walk/normal", GaitClass::kWalk, 1.3f, 0.2f, 0, 110},
    {"locomotion/walk/slow", GaitClass::kWalk, 0.8f, 0.15f, 0, 90},
    {"locomotion/walk/fast", GaitClass::kWalk, 1.8f, 0.2f, 0, 125},
    {"locomotion/walk/back", GaitClass::kWalk, 0.8f, 0.2f, 180, 105},
    {"locomotion/walk/left", GaitClass::kWalk, 0.9f, 0.2f, 90, 105},
    {"locomotion/walk/right", GaitClass::kWalk, 0.9f, 0.2f, -90, 105},
    {"locomotion/run/jog", GaitClass::kRun, 2.4f, 0.3f, 0, 160},
    {"locomotion/run/normal", GaitClass::kRun, 3.2f, 0.4f, 0, 170},
    {"locomotion/run/sprint", GaitClass::kRun, 5.0f, 0.6f, 0, 190},
    {"locomotion/run/back", GaitClass::kRun, 2.0f, 0.3f, 180, 165},
    {"locomotion/sneak", GaitClass::kWalk, 0.6f, 0.15f, 0, 80},
    {"locomotion/limp", GaitClass::kWalk, 0.7f, 0.2f, 0, 85},
    {"locomotion/jump/forward", GaitClass::kJump, 2.0f, 0.5f, 0, 100},
    {"locomotion/jump/up", GaitClass::kJump, 0.2f, 0.1f, 0, 60},
    {"locomotion/stairs/up", GaitClass::kWalk, 0.6f, 0.15f, 0, 95},
    {"locomotion/stairs/down", GaitClass::kWalk, 0.7f, 0.15f, 0, 100},
    {"idle/stand", GaitClass::kStationary, 0.03f, 0.02f, 0, 0},
    {"idle/shift", GaitClass::kStationary, 0.05f, 0.03f, 0, 0},
    {"gesture/wave", GaitClass::kStationary, 0.02f, 0.01f, 0, 0},
    {"gesture/point", GaitClass::kWalk, 0.3f, 0.1f, 0, 40},
};

const char* const kStyles[] = {"normal", "happy",   "sad",         "angry",    "proud",
                               "tired",  "old",     "childish",    "giant",    "feminine",
                               "active", "musical", "masculinity", "chimpira", "not-confident"};

}  // namespace

Status MakeSyntheticLibrary(Library& library, int segments, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  Skeleton skeleton;
  skeleton.name = "synthetic point";
  skeleton.joints.push_back({"root", -1, glm::vec3(0.0f), std::nullopt});
  auto skeleton_id = library.PutSkeleton(skeleton);
  if (!skeleton_id.ok()) return skeleton_id.status();
  auto transaction = library.BeginTransaction();
  if (!transaction.ok()) return transaction.status();
  constexpr double kFps = 30.0;
  constexpr int kCycles = 10;
  int made = 0;
  for (int clip_number = 0; made < segments; ++clip_number) {
    const SyntheticType& type = kTypes[rng() % std::size(kTypes)];
    const bool cycles = type.cadence > 0;
    const float cycle_seconds = cycles ? 120.0f / type.cadence : 1.0f;
    const int frames = static_cast<int>(std::lround(kCycles * cycle_seconds * kFps)) + 1;
    Clip clip;
    char name[64];
    std::snprintf(name, sizeof name, "synthetic-%07d", clip_number);
    clip.name = name;
    clip.group = type.group;
    clip.skeleton_id = *skeleton_id;
    clip.joint_count = 1;
    clip.fps = kFps;
    clip.root_positions.assign(frames, glm::vec3(0.0f, 0.9f, 0.0f));
    clip.rotations.assign(frames, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    clip.tags["style"] = kStyles[rng() % std::size(kStyles)];
    clip.tags["actor"] = "a" + std::to_string(rng() % 20);
    auto id = library.PutClip(clip);
    if (!id.ok()) return id.status();

    ClipAnalysis a;
    a.frame_count = frames;
    a.fps = kFps;
    a.feet = FeetSource::kNames;
    a.gait = type.gait;
    a.leg_length = 0.85f;
    a.ground_height = 0.04f;
    const float speed = std::max(0.01f, type.speed + type.speed_sd * normal(rng));
    const bool curving = unit(rng) < 0.2f;
    const float turn = static_cast<float>((curving ? 40.0f * (unit(rng) < 0.5f ? -1 : 1) : 0.0f) +
                                          5.0f * normal(rng)) *
                       static_cast<float>(kDeg);
    const float heading = static_cast<float>((unit(rng) * 360.0f - 180.0f) * kDeg);
    const float direction = static_cast<float>(
        std::remainder((type.direction_deg + 5.0f * normal(rng)) * kDeg, 2.0 * kPi));
    a.facts.speed = speed;
    a.facts.turn_rate = turn;
    a.facts.travel_heading = speed > 0.13f ? heading : kNoFact;
    a.facts.travel_direction = speed > 0.13f ? direction : kNoFact;
    a.facts.vertical_range = 0.05f + 0.05f * unit(rng);
    a.facing_start = heading;
    a.turn_angle = turn * static_cast<float>((frames - 1) / kFps);
    a.speed_min = a.speed_max = speed;
    if (cycles) {
      a.facts.cadence = type.cadence * (1.0f + 0.05f * normal(rng));
      a.facts.stride = speed * 120.0f / a.facts.cadence;
      a.step_count = 2 * kCycles;
      const int period = static_cast<int>(std::lround(cycle_seconds * kFps));
      for (int c = 0; c < kCycles && made < segments; ++c, ++made) {
        GaitCycle cycle;
        cycle.foot = Side::kLeft;
        cycle.first = c * period;
        cycle.last = std::min(frames - 1, (c + 1) * period);
        cycle.gait = type.gait == GaitClass::kJump ? GaitClass::kRun : type.gait;
        cycle.facts = a.facts;
        cycle.facts.speed = speed * (1.0f + 0.05f * normal(rng));
        cycle.facts.stride = a.facts.stride * (1.0f + 0.04f * normal(rng));
        cycle.facts.turn_rate = turn + static_cast<float>(3.0 * kDeg) * normal(rng);
        a.speed_min = std::min(a.speed_min, cycle.facts.speed);
        a.speed_max = std::max(a.speed_max, cycle.facts.speed);
        a.cycles.push_back(cycle);
      }
    }
    MOTIONKB_RETURN_IF_ERROR(library.PutClipAnalysis(*id, a));
  }
  return transaction->Commit();
}

namespace {

// ------------------------------------------------------------------ queries

// Queries like a runtime's: a motion type, a speed range and a gait class (three filters),
// ranked by closeness to a speed and to going straight (two targets). Made from the index's
// own entries so that they find something.
std::vector<SearchQuery> MakeQueries(const ClipIndex& index, int count, std::mt19937& rng) {
  std::vector<size_t> candidates;
  for (size_t i = 0; i < index.entry_count(); ++i) {
    if (index.kind(i) == EntryKind::kClip && std::isfinite(index.fact(Fact::kSpeed, i)) &&
        index.gait(i) != GaitClass::kUnknown) {
      candidates.push_back(i);
    }
  }
  std::vector<SearchQuery> queries;
  if (candidates.empty()) return queries;
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  for (int k = 0; k < count; ++k) {
    const size_t e = candidates[rng() % candidates.size()];
    const std::string& path = index.group_path(index.entry_group(e));
    const size_t slash = path.rfind('/');
    SearchQuery q;
    q.types.push_back(slash == std::string::npos ? path : path.substr(0, slash));
    const double v = index.fact(Fact::kSpeed, e);
    q.ranges[static_cast<int>(Fact::kSpeed)] = FactRange{v - 0.3, v + 0.3};
    q.gaits.push_back(index.gait(e));
    q.targets.push_back({Fact::kSpeed, v + jitter(rng), 1.0});
    q.targets.push_back({Fact::kTurnRate, 0.0, 1.0});
    q.level = SearchLevel::kAll;
    q.limit = 10;
    queries.push_back(std::move(q));
  }
  return queries;
}

// The baseline: the same filters and ranking by a plain scan over every entry of the same
// index, matching the type on each entry's group path, then a partial sort.
size_t BruteForce(const ClipIndex& index, const SearchQuery& q,
                  std::vector<std::pair<double, size_t>>& scratch) {
  scratch.clear();
  const std::string type = *NormalizeGroupPath(q.types.front());
  const FactRange& speed = *q.ranges[static_cast<int>(Fact::kSpeed)];
  const double s0 = index.spread(Fact::kSpeed), s1 = index.spread(Fact::kTurnRate);
  for (size_t i = 0; i < index.entry_count(); ++i) {
    if (!GroupHasType(index.group_path(index.entry_group(i)), type)) continue;
    if (index.gait(i) != q.gaits.front()) continue;
    const double v = index.fact(Fact::kSpeed, i), t = index.fact(Fact::kTurnRate, i);
    if (!(v >= speed.lo && v <= speed.hi) || std::isnan(t)) continue;
    const double dv = (v - q.targets[0].value) / s0, dt = t / s1;
    scratch.emplace_back(dv * dv + dt * dt, i);
  }
  const size_t keep = std::min<size_t>(scratch.size(), q.limit);
  std::partial_sort(scratch.begin(), scratch.begin() + keep, scratch.end());
  return scratch.size();
}

// The persisted form's answer: the same filters through the R*Trees and SQL.
class SqlBaseline {
 public:
  static Result<SqlBaseline> Open(const std::string& path) {
    sqlite3* db = nullptr;
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      sqlite3_close_v2(db);
      return Status::IoError(path + ": cannot open for the SQL baseline");
    }
    SqlBaseline baseline(db);
    const char* type_match =
        "(g.path = ?4 OR g.path LIKE ?4 || '/%' OR g.path LIKE '%/' || ?4 OR g.path LIKE '%/' "
        "|| ?4 || '/%')";
    const std::string sql =
        std::string(
            "SELECT id, score FROM (SELECT a.clip_id AS id, (a.speed - ?1) * (a.speed - "
            "?1) * ?5 + a.turn_rate * a.turn_rate * ?6 AS score FROM clip_ranges r JOIN "
            "clip_analysis a ON a.clip_id = r.clip_id JOIN clips c ON c.id = a.clip_id "
            "JOIN groups g ON g.id = c.group_id WHERE r.speed_max >= ?2 AND r.speed_min "
            "<= ?3 AND a.speed BETWEEN ?2 AND ?3 AND a.gait_class = ?7 AND ") +
        type_match +
        " UNION ALL SELECT s.id, (s.speed - ?1) * (s.speed - ?1) * ?5 + s.turn_rate * "
        "s.turn_rate * ?6 FROM segment_ranges r JOIN clip_segments s ON s.id = r.segment_id "
        "JOIN clips c ON c.id = s.clip_id JOIN groups g ON g.id = c.group_id WHERE r.speed_min "
        ">= ?2 AND r.speed_max <= ?3 AND s.gait_class = ?8 AND " +
        type_match + ") ORDER BY score LIMIT 10";
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &baseline.statement_, nullptr) != SQLITE_OK) {
      return Status::IoError(std::string("SQL baseline: ") + sqlite3_errmsg(db));
    }
    return baseline;
  }
  SqlBaseline(SqlBaseline&& other) noexcept
      : db_(std::exchange(other.db_, nullptr)),
        statement_(std::exchange(other.statement_, nullptr)) {}
  SqlBaseline& operator=(SqlBaseline&&) = delete;
  ~SqlBaseline() {
    sqlite3_finalize(statement_);
    sqlite3_close_v2(db_);
  }

  int Run(const SearchQuery& q, const ClipIndex& index) {
    const FactRange& speed = *q.ranges[static_cast<int>(Fact::kSpeed)];
    const double s0 = index.spread(Fact::kSpeed), s1 = index.spread(Fact::kTurnRate);
    const std::string type = *NormalizeGroupPath(q.types.front());
    const char* gait = GaitClassName(q.gaits.front());
    const char* cycle_gait = q.gaits.front() == GaitClass::kJump ? "run" : gait;
    sqlite3_bind_double(statement_, 1, q.targets[0].value);
    sqlite3_bind_double(statement_, 2, speed.lo);
    sqlite3_bind_double(statement_, 3, speed.hi);
    sqlite3_bind_text(statement_, 4, type.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_double(statement_, 5, 1.0 / (s0 * s0));
    sqlite3_bind_double(statement_, 6, 1.0 / (s1 * s1));
    sqlite3_bind_text(statement_, 7, gait, -1, SQLITE_STATIC);
    sqlite3_bind_text(statement_, 8, cycle_gait, -1, SQLITE_STATIC);
    int rows = 0;
    while (sqlite3_step(statement_) == SQLITE_ROW) ++rows;
    sqlite3_reset(statement_);
    return rows;
  }

 private:
  explicit SqlBaseline(sqlite3* db) : db_(db) {}
  sqlite3* db_ = nullptr;
  sqlite3_stmt* statement_ = nullptr;
};

// Rebuild, search and both baselines on one library file.
Result<json> MeasureLibrary(const std::string& path, const BenchSearchArgs& args) {
  std::vector<double> rebuild;
  std::unique_ptr<Library> library;
  ClipIndex index;
  for (int run = 0; run < 5; ++run) {
    library.reset();
    const auto start = Clock::now();
    auto opened = Library::Open(path, {.create_if_missing = false, .read_only = true});
    if (!opened.ok()) return opened.status();
    auto loaded = ClipIndex::Load(**opened);
    if (!loaded.ok()) return loaded.status();
    rebuild.push_back(Seconds(start));
    library = std::move(opened).value();
    index = std::move(loaded).value();
  }
  size_t clips = 0, segments = 0;
  for (size_t i = 0; i < index.entry_count(); ++i) {
    (index.kind(i) == EntryKind::kClip ? clips : segments) += 1;
  }
  std::mt19937 rng(7);
  const std::vector<SearchQuery> queries = MakeQueries(index, args.queries, rng);
  if (queries.empty()) return Status::InvalidArgument(path + ": no analysed clips to query");

  std::vector<double> search_us, clips_us, brute_us, sql_us;
  double matched = 0.0;
  std::vector<std::pair<double, size_t>> scratch;
  size_t sink = 0;
  for (int r = 0; r < args.repeat; ++r) {
    for (const SearchQuery& q : queries) {
      auto start = Clock::now();
      auto result = Search(index, q);
      search_us.push_back(Seconds(start) * 1e6);
      if (!result.ok()) return result.status();
      if (r == 0) matched += static_cast<double>(result->matched);
      sink += result->hits.size();

      SearchQuery clip_level = q;
      clip_level.level = SearchLevel::kClips;
      start = Clock::now();
      auto clip_result = Search(index, clip_level);
      clips_us.push_back(Seconds(start) * 1e6);
      sink += clip_result.ok() ? clip_result->hits.size() : 0;

      start = Clock::now();
      sink += BruteForce(index, q, scratch);
      brute_us.push_back(Seconds(start) * 1e6);
    }
  }
  auto sql = SqlBaseline::Open(path);
  if (!sql.ok()) return sql.status();
  const size_t sql_queries = std::min<size_t>(queries.size(), 50);
  for (int r = 0; r < 3; ++r) {
    for (size_t k = 0; k < sql_queries; ++k) {
      const auto start = Clock::now();
      sink += static_cast<size_t>(sql->Run(queries[k], index));
      sql_us.push_back(Seconds(start) * 1e6);
    }
  }
  return json{{"path", path},
              {"clips", clips},
              {"segments", segments},
              {"entries", index.entry_count()},
              {"rebuild_at_open_ms_median", Median(rebuild) * 1e3},
              {"query",
               "type (group and descendants) + speed range +-0.3 m/s + gait class; ranked by "
               "speed and turn rate targets; clips and segments; limit 10"},
              {"queries", queries.size()},
              {"runs_per_query", args.repeat},
              {"mean_matched_entries", matched / static_cast<double>(queries.size())},
              {"search_us", Percentiles(search_us)},
              {"search_clips_only_us", Percentiles(clips_us)},
              {"baseline_brute_force_scan_us", Percentiles(brute_us)},
              {"baseline_sqlite_rtree_us", Percentiles(sql_us)},
              {"checksum", sink}};
}

}  // namespace

int RunSearchBenchmark(const BenchSearchArgs& args) {
  if (args.library.empty() && args.synthetic <= 0) {
    std::fprintf(stderr, "motionkb: give --library FILE and/or --synthetic N\n");
    return 2;
  }
  json libraries = json::array();
  if (!args.library.empty()) {
    auto measured = MeasureLibrary(args.library, args);
    if (!measured.ok()) {
      std::fprintf(stderr, "motionkb: %s\n", measured.status().message().c_str());
      return 1;
    }
    (*measured)["name"] = "library";
    libraries.push_back(std::move(measured).value());
  }
  if (args.synthetic > 0) {
    const fs::path folder =
        fs::temp_directory_path() / ("motionkb-bench-search-" + std::to_string(::getpid()));
    fs::create_directories(folder);
    const std::string path = (folder / "synthetic.mkb").string();
    const auto start = Clock::now();
    {
      auto library = Library::Open(path);
      if (!library.ok()) {
        std::fprintf(stderr, "motionkb: %s\n", library.status().message().c_str());
        return 1;
      }
      Status made = MakeSyntheticLibrary(**library, args.synthetic);
      if (!made.ok()) {
        std::fprintf(stderr, "motionkb: %s\n", made.message().c_str());
        fs::remove_all(folder);
        return 1;
      }
    }
    const double build_seconds = Seconds(start);
    auto measured = MeasureLibrary(path, args);
    fs::remove_all(folder);
    if (!measured.ok()) {
      std::fprintf(stderr, "motionkb: %s\n", measured.status().message().c_str());
      return 1;
    }
    (*measured)["name"] = "synthetic";
    (*measured)["path"] = "(temporary)";
    (*measured)["build_seconds"] = build_seconds;
    libraries.push_back(std::move(measured).value());
  }
  std::cout << JsonText(
                   json{{"benchmark", "search"},
                        {"statistic",
                         "per-call latency percentiles in microseconds over queries x runs; index "
                         "rebuild (open + load) median of 5"},
                        {"libraries", std::move(libraries)}},
                   2)
            << '\n';
  return 0;
}

int RunAnalysisBenchmark(const BenchAnalyzeArgs& args) {
  const std::vector<std::string> files = CollectMotionFiles({args.dir});
  struct Item {
    Skeleton skeleton;
    Clip clip;
    SkeletonFeet feet;
    TrackBuffers tracks;
  };
  std::vector<Item> items;
  BvhReader reader;
  int64_t frames = 0;
  int min_joints = 1 << 30, max_joints = 0;
  for (const std::string& file : files) {
    if (fs::path(file).extension() != ".bvh" && fs::path(file).extension() != ".BVH") continue;
    auto motion = reader.ReadFile(file);
    if (!motion.ok()) {
      std::fprintf(stderr, "motionkb: %s\n", motion.status().message().c_str());
      return 1;
    }
    Item item{std::move(motion->skeleton), std::move(motion->clip), {}, {}};
    item.feet = DetectFeet(item.skeleton);
    frames += item.clip.frame_count();
    min_joints = std::min(min_joints, item.skeleton.joint_count());
    max_joints = std::max(max_joints, item.skeleton.joint_count());
    items.push_back(std::move(item));
  }
  if (items.empty()) {
    std::fprintf(stderr, "motionkb: no .bvh files in %s\n", args.dir.c_str());
    return 1;
  }
  std::vector<double> whole, tracks_only, full_fk;
  ClipAnalysis analysis;
  TrackBuffers buffers;
  std::vector<JointTransform> world;
  double sink = 0.0;
  for (int run = 0; run < args.repeat; ++run) {
    auto start = Clock::now();
    for (Item& item : items) {
      (void)AnalyzeClip(item.skeleton, item.clip, item.feet, {}, &analysis, &buffers);
      sink += analysis.facts.speed;
    }
    whole.push_back(Seconds(start));
    for (Item& item : items) {
      if (item.feet.found()) (void)ExtractTracks(item.skeleton, item.clip, item.feet, &item.tracks);
    }
    start = Clock::now();
    for (Item& item : items) {
      if (!item.feet.found()) continue;
      (void)AnalyzeTracks(item.tracks.tracks, {}, &analysis);
      sink += analysis.facts.speed;
    }
    tracks_only.push_back(Seconds(start));
    start = Clock::now();
    for (Item& item : items) {
      world.resize(static_cast<size_t>(item.clip.frame_count()) * item.skeleton.joint_count());
      (void)ComputeWorldPoses(item.skeleton, item.clip, world);
      sink += world.back().position.x;
    }
    full_fk.push_back(Seconds(start));
  }
  const double per_k = 1e3 * 1e3 / static_cast<double>(frames);  // seconds -> ms per 1000 frames
  std::cout
      << JsonText(
             json{{"benchmark", "analyze"},
                  {"input",
                   {{"dir", args.dir},
                    {"files", items.size()},
                    {"frames", frames},
                    {"joints_per_clip", {min_joints, max_joints}}}},
                  {"runs", args.repeat},
                  {"statistic", "median"},
                  {"analysis_ms_per_1000_frames", Median(whole) * per_k},
                  {"analysis_without_kinematics_ms_per_1000_frames", Median(tracks_only) * per_k},
                  {"baseline_full_forward_kinematics_ms_per_1000_frames", Median(full_fk) * per_k},
                  {"note",
                   "analysis = forward kinematics of the followed joints (pelvis, hips, feet, "
                   "toes and their ancestors) + contacts, steps, cycles, gait class and "
                   "trajectory facts; the baseline is world transforms of every joint"},
                  {"checksum", sink}},
             2)
      << '\n';
  return 0;
}

}  // namespace motionkb
