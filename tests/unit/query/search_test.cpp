// Search over a library of synthetic clips whose facts are known: filters, ranking, ties,
// levels, free text, persistence and rebuild, migration (the flags and the command line:
// tests/integration/search_cli_test.cpp; the clips: tests/support/search_library.h).

#include "query/search.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "base/angles.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "tests/support/search_library.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using testing::GaitSpec;
using testing::Planned;
using testing::PlannedClips;
using testing::SearchWriteTest;

class SearchTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    path_ = dir_->File("search.mkb");
    auto library = Library::Open(path_);
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    for (Planned& p : PlannedClips()) {
      auto skeleton = (*library)->PutSkeleton(p.gait.skeleton);
      ASSERT_TRUE(skeleton.ok()) << skeleton.status().ToString();
      Clip& clip = p.gait.clip;
      clip.name = p.name;
      clip.group = p.group;
      clip.tags = p.tags;
      clip.description = p.description;
      clip.skeleton_id = *skeleton;
      auto id = (*library)->PutClip(clip);
      ASSERT_TRUE(id.ok()) << p.name << ": " << id.status().ToString();
    }
    library_ = library->release();
    auto index = ClipIndex::Load(*library_);
    ASSERT_TRUE(index.ok()) << index.status().ToString();
    index_ = new ClipIndex(std::move(index).value());
  }
  static void TearDownTestSuite() {
    delete index_;
    delete library_;
    delete dir_;
  }

  static std::vector<SearchHit> Find(const SearchQuery& query) {
    auto result = Search(*library_, *index_, query);
    EXPECT_TRUE(result.ok()) << result.status().ToString();
    return result.ok() ? result->hits : std::vector<SearchHit>{};
  }
  static std::vector<std::string> Names(const std::vector<SearchHit>& hits) {
    std::vector<std::string> names;
    for (const SearchHit& h : hits) names.push_back(h.clip_name);
    return names;
  }
  static std::set<std::string> NameSet(const SearchQuery& query) {
    std::vector<std::string> names = Names(Find(query));
    return {names.begin(), names.end()};
  }
  static SearchQuery All() {
    SearchQuery q;
    q.limit = 1000;
    return q;
  }

  static testing::TempDir* dir_;
  static std::string path_;
  static Library* library_;
  static ClipIndex* index_;
};

testing::TempDir* SearchTest::dir_ = nullptr;
std::string SearchTest::path_;
Library* SearchTest::library_ = nullptr;
ClipIndex* SearchTest::index_ = nullptr;

TEST_F(SearchTest, IndexHoldsEveryClipAndEveryGaitCycle) {
  const int clips = static_cast<int>(PlannedClips().size());
  EXPECT_EQ(index_->clip_count(), clips);
  size_t cycles = 0;
  for (int c = 0; c < index_->clip_count(); ++c) {
    auto analysis = library_->GetClipAnalysis(index_->clip_id(c));
    ASSERT_TRUE(analysis.ok());
    cycles += analysis->cycles.size();
  }
  EXPECT_GT(cycles, 30u);
  EXPECT_EQ(index_->entry_count(), clips + cycles);
  // Clips are ordered by name; every entry lies in its group's range.
  for (int c = 1; c < index_->clip_count(); ++c) {
    EXPECT_LT(index_->clip_name(c - 1), index_->clip_name(c));
  }
  size_t covered = 0;
  for (EntryKind kind : {EntryKind::kClip, EntryKind::kSegment}) {
    for (int g = 0; g < index_->group_count(); ++g) {
      auto [begin, end] = index_->GroupRange(kind, g);
      for (size_t i = begin; i < end; ++i) {
        EXPECT_EQ(index_->entry_group(i), g);
        EXPECT_EQ(index_->kind(i), kind);
      }
      covered += end - begin;
    }
  }
  EXPECT_EQ(covered, index_->entry_count());
}

TEST(GroupTypeTest, ATypeIsWholeConsecutiveSegments) {
  EXPECT_TRUE(GroupHasType("walk", "walk"));
  EXPECT_TRUE(GroupHasType("walk/slow", "walk"));
  EXPECT_TRUE(GroupHasType("bandai/walk", "walk"));
  EXPECT_TRUE(GroupHasType("locomotion/walk/back", "locomotion/walk"));
  EXPECT_TRUE(GroupHasType("anything", ""));
  EXPECT_FALSE(GroupHasType("walk-back", "walk"));
  EXPECT_FALSE(GroupHasType("sleepwalk", "walk"));
  EXPECT_FALSE(GroupHasType("locomotion/walk", "locomotion/walk/back"));
  EXPECT_FALSE(GroupHasType("walk/locomotion", "locomotion/walk"));
}

// The hint for a type no group has (query/search.h NearestGroups).
TEST(GroupTypeTest, NearestGroupsAreTheClosestSpellingsOfTheType) {
  std::vector<ClipIndex::ClipRecord> clips;
  int64_t id = 0;
  for (const char* group :
       {"bandai/walk", "bandai/walk-back", "bandai/run", "bandai/dash", "samples/idle"}) {
    ClipIndex::ClipRecord clip;
    clip.id = ++id;
    clip.name = std::string("clip-") + std::to_string(id);
    clip.group = group;
    clips.push_back(std::move(clip));
  }
  const ClipIndex index = ClipIndex::Build(std::move(clips), {});
  using Groups = std::vector<std::string>;
  EXPECT_EQ(NearestGroups(index, "walk-bak"),
            (Groups{"bandai/walk-back", "bandai/walk", "bandai"}));
  EXPECT_EQ(NearestGroups(index, "rnu", 1), Groups{"bandai/run"});
  // Several segments compare with as many consecutive segments; ancestors are groups too.
  EXPECT_EQ(NearestGroups(index, "bandia/run", 2), (Groups{"bandai/run", "bandai"}));
  EXPECT_EQ(NearestGroups(index, "bandi", 1), Groups{"bandai"});
  EXPECT_TRUE(NearestGroups(ClipIndex::Build({}, {}), "walk").empty());
  // A search for such a type names it; a type that exists is not named.
  SearchQuery query;
  query.types = {"walk", "wlak"};
  auto result = Search(index, query);
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(result->unknown_types.size(), 1u);
  EXPECT_EQ(result->unknown_types[0].type, "wlak");
  EXPECT_EQ(result->unknown_types[0].nearest.front(), "bandai/walk");
  EXPECT_EQ(result->matched, 1u) << "walk still matches bandai/walk";
}

TEST_F(SearchTest, TypeMatchesTheGroupAndItsDescendants) {
  SearchQuery q = All();
  q.types = {"walk"};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-straight-normal", "walk-straight-tired",
                                               "walk-left-curve", "walk-right-curve", "walk-back",
                                               "walk-back-brisk", "walk-side-left"}))
      << "walk-fast is another type";
  q.types = {"walk/back", "idle"};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-back", "walk-back-brisk", "stand"}));
  q.types = {"locomotion"};
  EXPECT_EQ(NameSet(q).size(), 11u);
  q.types = {"swim"};
  EXPECT_TRUE(Find(q).empty());
}

TEST_F(SearchTest, TagsMustBeThereOrMustNot) {
  SearchQuery q = All();
  q.with_tags = {{"style", "tired"}};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-straight-tired", "walk-right-curve",
                                               "walk-back", "run-3.4", "stand"}));
  q.with_tags = {{"style", "tired"}, {"gait", "run"}};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"run-3.4"}));
  q.with_tags = {};
  q.without_tags = {{"style", std::nullopt}};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"jumps"})) << "the only clip without a style";
  q.without_tags = {{"style", "normal"}, {"style", "tired"}};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walkfast", "run-left-40", "jumps"}));
  q.without_tags = {};
  q.with_tags = {{"style", "sleepy"}};
  EXPECT_TRUE(Find(q).empty());
}

TEST_F(SearchTest, TheDerivedGaitTagNeverOverridesTheUsersOwn) {
  SearchQuery q = All();
  q.with_tags = {{"gait", "stationary"}};
  EXPECT_TRUE(Find(q).empty()) << "'stand' carries its own gait=idle tag";
  q.with_tags = {{"gait", "idle"}};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"stand"}));
  q.with_tags = {};
  q.gaits = {GaitClass::kStationary};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"stand"})) << "the gait class is still derived";
  auto info = library_->FindClip("stand");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->tags.at("gait"), "idle") << "analysis wrote nothing into the user's tags";
}

TEST_F(SearchTest, GaitClassFilter) {
  SearchQuery q = All();
  q.gaits = {GaitClass::kRun};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"run-2.6", "run-3.4", "run-left-40"}));
  q.gaits = {GaitClass::kJump, GaitClass::kStationary};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"jumps", "stand"}));
}

TEST_F(SearchTest, SpeedRangeFiltersAndSpeedTargetRanks) {
  SearchQuery q = All();
  q.ranges[static_cast<int>(Fact::kSpeed)] = FactRange{2.5, 3.0};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"run-2.6", "run-left-40"}));
  q = All();
  q.types = {"run"};
  q.targets = {{Fact::kSpeed, 3.3, 1.0}};
  const auto hits = Find(q);
  ASSERT_EQ(hits.size(), 3u);
  EXPECT_EQ(hits[0].clip_name, "run-3.4");
  EXPECT_EQ(hits[2].clip_name, "run-2.6");
  EXPECT_LE(hits[0].score, hits[1].score);
  EXPECT_NEAR(hits[0].facts[static_cast<int>(Fact::kSpeed)], 3.4, 0.07);
}

TEST_F(SearchTest, TurnRateKeepsItsSign) {
  SearchQuery q = All();
  q.ranges[static_cast<int>(Fact::kTurnRate)] = FactRange{-1.0, -10.0 * kDeg};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-right-curve"}));
  q.ranges[static_cast<int>(Fact::kTurnRate)] = FactRange{10.0 * kDeg, 1.0};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-left-curve", "run-left-40"}));
  q = All();
  q.gaits = {GaitClass::kRun};
  q.targets = {{Fact::kTurnRate, 40.0 * kDeg, 1.0}};
  EXPECT_EQ(Find(q).front().clip_name, "run-left-40") << "a run turning left at 40 deg/s";
}

TEST_F(SearchTest, DirectionArcsWrapThroughBackward) {
  SearchQuery q = All();
  q.ranges[static_cast<int>(Fact::kTravelDirection)] = FactRange{135.0 * kDeg, -135.0 * kDeg};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-back", "walk-back-brisk"}));
  // The same arc written the other way round the circle.
  q.ranges[static_cast<int>(Fact::kTravelDirection)] = FactRange{135.0 * kDeg, 225.0 * kDeg};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-back", "walk-back-brisk"}));
  q.level = SearchLevel::kSegments;
  for (const SearchHit& h : Find(q)) {
    EXPECT_TRUE(h.clip_name == "walk-back" || h.clip_name == "walk-back-brisk") << h.clip_name;
  }
  q.level = SearchLevel::kClips;
  q.ranges[static_cast<int>(Fact::kTravelDirection)] = FactRange{45.0 * kDeg, 135.0 * kDeg};
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-side-left"}));
  // The world heading: straight clips start facing 20 degrees.
  q = All();
  q.ranges[static_cast<int>(Fact::kTravelHeading)] = FactRange{-30.0 * kDeg, 70.0 * kDeg};
  const std::set<std::string> ahead = NameSet(q);
  EXPECT_TRUE(ahead.count("walk-straight-normal"));
  EXPECT_TRUE(ahead.count("run-2.6"));
  EXPECT_FALSE(ahead.count("walk-back")) << "it travels toward 200 degrees";
  EXPECT_FALSE(ahead.count("walk-side-left")) << "it travels toward 110 degrees";
  // Ranking on the circle: 179 and -179 degrees are 2 degrees apart.
  q = All();
  q.types = {"walk"};
  q.targets = {{Fact::kTravelDirection, -179.0 * kDeg, 1.0}};
  const auto hits = Find(q);
  ASSERT_GE(hits.size(), 2u);
  EXPECT_TRUE(hits[0].clip_name.rfind("walk-back", 0) == 0) << hits[0].clip_name;
  EXPECT_TRUE(hits[1].clip_name.rfind("walk-back", 0) == 0) << hits[1].clip_name;
}

TEST_F(SearchTest, WeightsShiftTheRankingAndTiesBreakByName) {
  SearchQuery q = All();
  q.types = {"walk"};
  q.targets = {{Fact::kSpeed, 1.2, 1.0}, {Fact::kTurnRate, -30.0 * kDeg, 1.0}};
  EXPECT_EQ(Find(q).front().clip_name, "walk-right-curve");
  q.targets[1].value = 30.0 * kDeg;
  EXPECT_EQ(Find(q).front().clip_name, "walk-left-curve");
  // Weight 0 on the turn: only speed counts, and three walks go at 1.2 m/s.
  q.targets[1].weight = 0.0;
  const auto hits = Find(q);
  ASSERT_GE(hits.size(), 4u);
  EXPECT_EQ((std::set<std::string>{hits[0].clip_name, hits[1].clip_name, hits[2].clip_name}),
            (std::set<std::string>{"walk-left-curve", "walk-right-curve", "walk-back-brisk"}));
  // No targets: every score is 0 and the order is by name, the same every time.
  q = All();
  const auto first = Names(Find(q));
  std::vector<std::string> sorted = first;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(first, sorted);
  EXPECT_EQ(Names(Find(q)), first);
}

TEST_F(SearchTest, SegmentsAreGaitCyclesInsideTheirClip) {
  SearchQuery q;
  q.types = {"run"};
  q.level = SearchLevel::kSegments;
  q.targets = {{Fact::kSpeed, 2.6, 1.0}};
  q.limit = 5;
  const auto hits = Find(q);
  ASSERT_EQ(hits.size(), 5u);
  for (const SearchHit& h : hits) {
    EXPECT_EQ(h.kind, EntryKind::kSegment);
    EXPECT_GE(h.segment, 0);
    EXPECT_EQ(h.clip_name, "run-2.6") << "its cycles are the closest to 2.6 m/s";
    EXPECT_GT(h.last_frame, h.first_frame);
    auto info = library_->GetClipInfo(h.clip_id);
    ASSERT_TRUE(info.ok());
    EXPECT_LT(h.last_frame, info->frame_count);
    EXPECT_NEAR(h.facts[static_cast<int>(Fact::kDuration)], 120.0 / 170.0, 0.05);
    EXPECT_EQ(h.gait, GaitClass::kRun);
  }
  q.level = SearchLevel::kAll;
  q.limit = 1000;
  bool clip = false, segment = false;
  for (const SearchHit& h : Find(q)) (h.kind == EntryKind::kClip ? clip : segment) = true;
  EXPECT_TRUE(clip && segment);
}

TEST_F(SearchTest, FreeTextMatchesWordsOfNamesAndDescriptions) {
  SearchQuery q = All();
  q.text = "tired";
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-straight-tired"}));
  q.text = "drag";  // a prefix of "dragging" in a description
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-straight-tired"}));
  q.text = "walk room";  // every word must match
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-straight-normal"}));
  q.text = "WALK back";
  EXPECT_EQ(NameSet(q), (std::set<std::string>{"walk-back", "walk-back-brisk"}));
  q.text = "?!";
  auto result = Search(*library_, *index_, q);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("no word"), std::string::npos);
}

TEST_F(SearchTest, LimitKeepsTheBest) {
  SearchQuery q;
  q.targets = {{Fact::kSpeed, 1.3, 1.0}};
  q.limit = 3;
  const auto three = Find(q);
  ASSERT_EQ(three.size(), 3u);
  q.limit = 1000;
  const auto all = Find(q);
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(three[i].clip_name, all[i].clip_name);
}

TEST_F(SearchTest, MalformedQueriesSayWhatIsWrong) {
  auto message = [](const SearchQuery& q) {
    auto result = Search(*index_, q);
    EXPECT_FALSE(result.ok());
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    return result.status().message();
  };
  SearchQuery q;
  q.types = {"walk//back"};
  EXPECT_NE(message(q).find("walk//back"), std::string::npos);
  q = {};
  q.ranges[static_cast<int>(Fact::kStride)] = FactRange{1.5, 1.2};
  EXPECT_NE(message(q).find("stride range"), std::string::npos);
  q = {};
  q.ranges[static_cast<int>(Fact::kTravelDirection)] = FactRange{1.0, INFINITY};
  EXPECT_NE(message(q).find("both ends"), std::string::npos);
  q = {};
  q.targets = {{Fact::kCadence, 100.0, -1.0}};
  EXPECT_NE(message(q).find("cadence weight"), std::string::npos);
  q = {};
  q.targets = {{Fact::kSpeed, NAN, 1.0}};
  EXPECT_NE(message(q).find("speed target"), std::string::npos);
  q = {};
  q.limit = 0;
  EXPECT_NE(message(q).find("limit"), std::string::npos);
  q = {};
  q.with_tags = {{"", std::nullopt}};
  EXPECT_NE(message(q).find("no key"), std::string::npos);
}

TEST_F(SearchTest, TheStoredTablesRebuildTheSameIndexAtOpen) {
  auto reopened = Library::Open(path_, {.create_if_missing = false, .read_only = true});
  ASSERT_TRUE(reopened.ok()) << reopened.status().ToString();
  auto index = ClipIndex::Load(**reopened);
  ASSERT_TRUE(index.ok()) << index.status().ToString();
  EXPECT_EQ(index->entry_count(), index_->entry_count());
  SearchQuery q;
  q.level = SearchLevel::kAll;
  q.targets = {{Fact::kSpeed, 1.1, 1.0}, {Fact::kTurnRate, 0.0, 2.0}};
  q.limit = 20;
  auto a = Search(*index_, q), b = Search(*index, q);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->hits.size(), b->hits.size());
  for (size_t i = 0; i < a->hits.size(); ++i) {
    EXPECT_EQ(a->hits[i].clip_name, b->hits[i].clip_name);
    EXPECT_EQ(a->hits[i].first_frame, b->hits[i].first_frame);
    EXPECT_DOUBLE_EQ(a->hits[i].score, b->hits[i].score);
  }
}

// A raw connection for looking at the tables behind the Library's back.
class RawDb {
 public:
  explicit RawDb(const std::string& path) { sqlite3_open(path.c_str(), &db_); }
  ~RawDb() { sqlite3_close_v2(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;
  int64_t Int(const std::string& sql) {
    sqlite3_stmt* s = nullptr;
    int64_t value = -1;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) == SQLITE_OK &&
        sqlite3_step(s) == SQLITE_ROW) {
      value = sqlite3_column_int64(s, 0);
    } else {
      ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db_);
    }
    sqlite3_finalize(s);
    return value;
  }
  void Exec(const std::string& sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      ADD_FAILURE() << sql << ": " << (error ? error : "?");
    }
    sqlite3_free(error);
  }

 private:
  sqlite3* db_ = nullptr;
};

TEST_F(SearchWriteTest, RangesAndTextFollowTheClipsTables) {
  RawDb raw(path_);
  const int64_t segments = raw.Int("SELECT count(*) FROM clip_segments");
  EXPECT_GT(segments, 20);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM segment_ranges"), segments);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_ranges"), 7) << "every walk has cycles";
  // A clip's box holds its segments' values.
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_segments s JOIN clip_ranges r ON r.clip_id = "
                    "s.clip_id WHERE s.speed < r.speed_min - 1e-6 OR s.speed > r.speed_max + 1e-6"),
            0);
  // The R*Tree answers a range query like the index does.
  EXPECT_EQ(raw.Int("SELECT count(*) FROM segment_ranges WHERE speed_min >= 0.7 AND speed_max <= "
                    "0.9"),
            raw.Int("SELECT count(*) FROM clip_segments WHERE speed BETWEEN 0.7 AND 0.9"));

  auto info = library_->FindClip("walk-back");
  ASSERT_TRUE(info.ok());
  const std::string id = std::to_string(info->id);
  ASSERT_TRUE(library_->RenameClip(info->id, "walk-backwards-renamed").ok());
  auto renamed = library_->MatchClipText("renamed");
  ASSERT_TRUE(renamed.ok());
  EXPECT_EQ(*renamed, std::vector<int64_t>{info->id});
  ASSERT_TRUE(library_->RemoveClip(info->id).ok());
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_analysis WHERE clip_id = " + id), 0);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_segments WHERE clip_id = " + id), 0);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_ranges WHERE clip_id = " + id), 0);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM segment_ranges"),
            raw.Int("SELECT count(*) FROM clip_segments"));
  EXPECT_TRUE(library_->MatchClipText("renamed")->empty());
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_text WHERE clip_text MATCH 'back'"), 1)
      << "only walk-back-brisk is left";
  auto check = library_->Check();
  ASSERT_TRUE(check.ok());
  EXPECT_TRUE(check->ok()) << check->problems.front();
}

TEST_F(SearchWriteTest, ALibraryFromBeforeTheAnalysisTablesIsAnalysedOnOpen) {
  auto before = ClipIndex::Load(*library_);
  ASSERT_TRUE(before.ok());
  library_.reset();
  {
    // Take the file back to schema version 2: no analysis, no text index.
    RawDb raw(path_);
    raw.Exec(
        "DROP TABLE clip_text; DROP TABLE clip_ranges; DROP TABLE segment_ranges; "
        "DROP TABLE clip_segments; DROP TABLE clip_analysis; DROP TABLE skeleton_feet; "
        "DROP TRIGGER IF EXISTS clips_text_insert; DROP TRIGGER IF EXISTS clips_text_delete; "
        "DROP TRIGGER IF EXISTS clips_text_update; UPDATE schema_version SET version = 2;");
  }
  // A read-only open cannot migrate.
  auto read_only = Library::Open(path_, {.create_if_missing = false, .read_only = true});
  EXPECT_FALSE(read_only.ok());
  auto library = Library::Open(path_);
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  EXPECT_EQ((*library)->schema_version(), Library::kSchemaVersion);
  auto after = ClipIndex::Load(**library);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after->entry_count(), before->entry_count());
  auto check = (*library)->Check();
  ASSERT_TRUE(check.ok());
  EXPECT_TRUE(check->ok()) << check->problems.front();
  auto text = (*library)->MatchClipText("dragging");
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(text->size(), 1u) << "the text index was rebuilt from the clips";
}

TEST_F(SearchWriteTest, CheckReportsAClipWithoutAnalysis) {
  library_.reset();
  {
    RawDb raw(path_);
    raw.Exec(
        "DELETE FROM clip_analysis WHERE clip_id = (SELECT id FROM clips WHERE name = "
        "'walk-side-left')");
  }
  auto library = Library::Open(path_);
  ASSERT_TRUE(library.ok());
  auto check = (*library)->Check();
  ASSERT_TRUE(check.ok());
  ASSERT_EQ(check->problems.size(), 1u);
  EXPECT_NE(check->problems[0].find("walk-side-left"), std::string::npos);
  EXPECT_NE(check->problems[0].find("analyze"), std::string::npos);
}

}  // namespace
}  // namespace motionkb
