// Analysis and search on the real Bandai-Namco motion capture: what anyone watching the clips
// would say about them. The set is imported once for the whole binary; every test skips,
// saying why, when it is absent.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "app/library_import.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "query/search.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Imported {
  ClipInfo info;
  ClipAnalysis analysis;
  std::string content;  // walk, walk-back, run, ...
  std::string style;
};

class BandaiAnalysisTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto dir = testing::BandaiDir();
    if (!dir) return;
    temp_ = new testing::TempDir;
    auto library = Library::Open(temp_->File("bandai.mkb"));
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    ImportOptions options;
    options.name_pattern = *NamePattern::Parse("dataset-1_{group}_{style}_{_}");
    const ImportReport report =
        ImportMotionFiles(**library, CollectMotionFiles({dir->string()}), options);
    ASSERT_EQ(report.clips, 174);
    library_ = library->release();
    auto index = ClipIndex::Load(*library_);
    ASSERT_TRUE(index.ok()) << index.status().ToString();
    index_ = new ClipIndex(std::move(index).value());
    auto clips = library_->ListClips("");
    ASSERT_TRUE(clips.ok());
    clips_ = new std::vector<Imported>;
    for (const ClipInfo& info : *clips) {
      auto analysis = library_->GetClipAnalysis(info.id);
      ASSERT_TRUE(analysis.ok()) << analysis.status().ToString();
      clips_->push_back({info, *analysis, info.group, info.tags.at("style")});
    }
  }
  static void TearDownTestSuite() {
    delete clips_;
    delete index_;
    delete library_;
    delete temp_;
  }

  static std::vector<const Imported*> Content(const std::string& content) {
    std::vector<const Imported*> out;
    for (const Imported& c : *clips_) {
      if (c.content == content) out.push_back(&c);
    }
    return out;
  }
  static const Imported& Named(const std::string& name) {
    for (const Imported& c : *clips_) {
      if (c.info.name == name) return c;
    }
    throw std::runtime_error("no clip " + name);
  }
  static std::vector<SearchHit> Find(const SearchQuery& query) {
    auto result = Search(*index_, query);
    EXPECT_TRUE(result.ok()) << result.status().ToString();
    return result.ok() ? result->hits : std::vector<SearchHit>{};
  }

  static testing::TempDir* temp_;
  static Library* library_;
  static ClipIndex* index_;
  static std::vector<Imported>* clips_;
};

testing::TempDir* BandaiAnalysisTest::temp_ = nullptr;
Library* BandaiAnalysisTest::library_ = nullptr;
ClipIndex* BandaiAnalysisTest::index_ = nullptr;
std::vector<Imported>* BandaiAnalysisTest::clips_ = nullptr;

TEST_F(BandaiAnalysisTest, WalkIsSlowerThanRunIsSlowerThanDashInEveryStyle) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  std::map<std::string, std::map<std::string, std::vector<float>>> speeds;  // style, content
  for (const Imported& c : *clips_) speeds[c.style][c.content].push_back(c.analysis.facts.speed);
  int styles = 0;
  for (const auto& [style, by_content] : speeds) {
    if (!by_content.count("walk") || !by_content.count("run") || !by_content.count("dash")) {
      continue;
    }
    ++styles;
    const float run = by_content.at("run").front(), dash = by_content.at("dash").front();
    for (float walk : by_content.at("walk")) EXPECT_LT(walk, run) << style;
    EXPECT_LT(run, dash) << style;
  }
  EXPECT_EQ(styles, 15);
}

TEST_F(BandaiAnalysisTest, WalksWalkAndRunsRun) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  for (const char* content : {"walk", "walk-back", "walk-left", "walk-right"}) {
    for (const Imported* c : Content(content)) {
      EXPECT_EQ(c->analysis.gait, GaitClass::kWalk)
          << c->info.name << " is " << GaitClassName(c->analysis.gait) << ": "
          << ContactsText(c->analysis);
    }
  }
  for (const char* content : {"run", "dash"}) {
    for (const Imported* c : Content(content)) {
      EXPECT_EQ(c->analysis.gait, GaitClass::kRun)
          << c->info.name << " is " << GaitClassName(c->analysis.gait) << ": "
          << ContactsText(c->analysis);
    }
  }
  EXPECT_EQ(Content("walk").size(), 30u);
  EXPECT_EQ(Content("run").size(), 15u);
}

TEST_F(BandaiAnalysisTest, WalkingBackTravelsBehindTheFacing) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  ASSERT_EQ(Content("walk-back").size(), 15u);
  for (const Imported* c : Content("walk-back")) {
    const double direction = c->analysis.facts.travel_direction;
    ASSERT_FALSE(std::isnan(direction)) << c->info.name;
    EXPECT_GT(std::abs(direction), 135.0 * kDeg)
        << c->info.name << " travels " << direction / kDeg << " deg from its facing";
  }
  // And forward walks travel ahead of it.
  for (const Imported* c : Content("walk")) {
    EXPECT_LT(std::abs(c->analysis.facts.travel_direction), 45.0 * kDeg) << c->info.name;
  }
}

TEST_F(BandaiAnalysisTest, WalkLeftCrossesTowardPlusXAndWalkRightTowardMinusX) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  for (const char* content : {"walk-left", "walk-right"}) {
    const double toward = std::string(content) == "walk-left" ? 90.0 * kDeg : -90.0 * kDeg;
    ASSERT_EQ(Content(content).size(), 15u);
    for (const Imported* c : Content(content)) {
      const double heading = c->analysis.facts.travel_heading;
      EXPECT_LT(std::abs(std::remainder(heading - toward, 2.0 * std::numbers::pi)), 45.0 * kDeg)
          << c->info.name << " travels toward " << heading / kDeg << " deg";
    }
  }
}

TEST_F(BandaiAnalysisTest, InPlaceMotionsStayPut) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  for (const char* content : {"bow", "bye"}) {
    for (const Imported* c : Content(content)) {
      EXPECT_EQ(c->analysis.gait, GaitClass::kStationary)
          << c->info.name << ": " << ContactsText(c->analysis);
      EXPECT_EQ(c->analysis.step_count, 0) << c->info.name;
    }
  }
  for (const char* content : {"bow", "bye", "byebye", "guide", "respond", "call"}) {
    for (const Imported* c : Content(content)) {
      EXPECT_LT(c->analysis.facts.speed, 0.2f) << c->info.name;
    }
  }
}

TEST_F(BandaiAnalysisTest, GaitCyclesOfSteadyClipsAgreeWithTheClip) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  for (const char* content : {"walk", "run"}) {
    for (const Imported* c : Content(content)) {
      const ClipAnalysis& a = c->analysis;
      std::vector<float> speeds;
      for (const GaitCycle& cycle : a.cycles) {
        EXPECT_GE(cycle.first, 0);
        EXPECT_LT(cycle.last, c->info.frame_count);
        EXPECT_EQ(cycle.gait, a.gait) << c->info.name << " " << cycle.first;
        speeds.push_back(cycle.facts.speed);
      }
      // The typical cycle goes at about the clip's mean speed (which includes any pause).
      if (!speeds.empty()) {
        std::sort(speeds.begin(), speeds.end());
        EXPECT_NEAR(speeds[speeds.size() / 2], a.facts.speed, 0.2 * a.facts.speed) << c->info.name;
      }
      // Two steps per cycle: cadence x stride / 120 is the speed.
      if (std::isfinite(a.facts.cadence) && std::isfinite(a.facts.stride)) {
        EXPECT_NEAR(a.facts.cadence * a.facts.stride / 120.0, a.facts.speed, 0.2 * a.facts.speed)
            << c->info.name;
      }
    }
  }
}

TEST_F(BandaiAnalysisTest, SearchReturnsWhatAPersonWouldPick) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  // A run near 2.6 m/s.
  SearchQuery run;
  run.types = {"run"};
  run.targets = {{Fact::kSpeed, 2.6, 1.0}};
  auto hits = Find(run);
  ASSERT_FALSE(hits.empty());
  EXPECT_EQ(hits[0].group, "run");
  EXPECT_NEAR(hits[0].facts[static_cast<int>(Fact::kSpeed)], 2.6, 0.1);

  // Backward: anything walking backward under 1 m/s, clips and cycles. No forward walk.
  SearchQuery back;
  back.ranges[static_cast<int>(Fact::kTravelDirection)] = FactRange{135.0 * kDeg, -135.0 * kDeg};
  back.ranges[static_cast<int>(Fact::kSpeed)] = FactRange{0.2, 1.0};
  back.gaits = {GaitClass::kWalk};
  back.level = SearchLevel::kAll;
  back.limit = 1000;
  hits = Find(back);
  ASSERT_GT(hits.size(), 20u);
  for (const SearchHit& h : hits) {
    EXPECT_TRUE(h.group != "walk" && h.group != "walk-left" && h.group != "walk-right" &&
                h.group != "run" && h.group != "dash")
        << h.clip_name << " " << h.first_frame << "-" << h.last_frame;
    EXPECT_LE(h.facts[static_cast<int>(Fact::kSpeed)], 1.0);
  }
  back.level = SearchLevel::kClips;
  for (const SearchHit& h : Find(back)) EXPECT_EQ(h.group, "walk-back") << h.clip_name;

  // A tired walk at 1.3 m/s going straight: tired clips only, walks first.
  SearchQuery tired;
  tired.types = {"walk"};
  tired.with_tags = {{"style", "tired"}};
  tired.targets = {{Fact::kSpeed, 1.3, 1.0}, {Fact::kTurnRate, 0.0, 1.0}};
  tired.limit = 5;
  hits = Find(tired);
  ASSERT_EQ(hits.size(), 2u) << "two tired walks";
  for (const SearchHit& h : hits) EXPECT_EQ(Named(h.clip_name).style, "tired");
  tired.types = {};
  tired.limit = 100;
  hits = Find(tired);
  EXPECT_GT(hits.size(), 5u);
  for (const SearchHit& h : hits) EXPECT_EQ(Named(h.clip_name).style, "tired") << h.clip_name;

  // A run turning left: the left-turning runs come first.
  SearchQuery left;
  left.gaits = {GaitClass::kRun};
  left.targets = {{Fact::kTurnRate, 40.0 * kDeg, 1.0}};
  left.level = SearchLevel::kSegments;
  hits = Find(left);
  ASSERT_FALSE(hits.empty());
  EXPECT_GT(hits[0].facts[static_cast<int>(Fact::kTurnRate)], 0.0f) << hits[0].clip_name;
}

}  // namespace
}  // namespace motionkb
