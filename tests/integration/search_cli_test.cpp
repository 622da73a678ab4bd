// The search flags (api/cli/cli_analysis.h: QueryFromFlags) and `motionkb query search`, `show`,
// `analyze` and `feet` through the real binary, over the search tests' synthetic library
// (tests/support/search_library.h).

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/cli/cli_analysis.h"
#include "base/angles.h"
#include "db/library.h"
#include "tests/support/search_library.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using testing::SearchWriteTest;

// ---------------------------------------------------------------- flags

Result<SearchQuery> Flags(std::function<void(SearchFlags&)> set) {
  SearchFlags flags;
  set(flags);
  return QueryFromFlags(flags);
}

std::string FlagError(std::function<void(SearchFlags&)> set) {
  auto query = Flags(std::move(set));
  EXPECT_FALSE(query.ok());
  return query.ok() ? "" : query.status().message();
}

TEST(SearchFlagsTest, NumbersRankAndRangesFilter) {
  auto q = Flags([](SearchFlags& f) {
    f.types = {"walk,run"};
    f.speed = {"1.3", "1.0..1.6"};
    f.turn_rate_deg = {"-40"};
    f.travel_dir_deg = {"135..-135"};
    f.duration = {"2.."};
    f.weights = {"speed=2"};
    f.tags = {"style=tired"};
    f.without_tags = {"bad"};
    f.gaits = {"walk", "run"};
    f.level = "segments";
    f.limit = 5;
  });
  ASSERT_TRUE(q.ok()) << q.status().ToString();
  EXPECT_EQ(q->types, (std::vector<std::string>{"walk", "run"}));
  ASSERT_EQ(q->targets.size(), 2u);
  EXPECT_EQ(q->targets[0].fact, Fact::kSpeed);
  EXPECT_DOUBLE_EQ(q->targets[0].value, 1.3);
  EXPECT_DOUBLE_EQ(q->targets[0].weight, 2.0);
  EXPECT_EQ(q->targets[1].fact, Fact::kTurnRate);
  EXPECT_NEAR(q->targets[1].value, -40.0 * kDeg, 1e-12) << "degrees become radians";
  const FactRange speed = *q->ranges[static_cast<int>(Fact::kSpeed)];
  EXPECT_DOUBLE_EQ(speed.lo, 1.0);
  EXPECT_DOUBLE_EQ(speed.hi, 1.6);
  const FactRange duration = *q->ranges[static_cast<int>(Fact::kDuration)];
  EXPECT_DOUBLE_EQ(duration.lo, 2.0);
  EXPECT_TRUE(std::isinf(duration.hi));
  EXPECT_NEAR(q->ranges[static_cast<int>(Fact::kTravelDirection)]->hi, -135.0 * kDeg, 1e-12);
  EXPECT_EQ(q->with_tags[0].value, std::optional<std::string>("tired"));
  EXPECT_EQ(q->without_tags[0].value, std::nullopt);
  EXPECT_EQ(q->gaits, (std::vector<GaitClass>{GaitClass::kWalk, GaitClass::kRun}));
  EXPECT_EQ(q->level, SearchLevel::kSegments);
  EXPECT_EQ(q->limit, 5);
}

TEST(SearchFlagsTest, BadValuesNameTheFlagAndTheValue) {
  std::string m = FlagError([](SearchFlags& f) { f.speed = {"fast"}; });
  EXPECT_NE(m.find("--speed 'fast'"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) { f.speed = {"1.2..abc"}; });
  EXPECT_NE(m.find("'abc' is not a number"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) { f.stride = {"1.5..1.2"}; });
  EXPECT_NE(m.find("--stride '1.5..1.2'"), std::string::npos) << m;
  EXPECT_NE(m.find("empty"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) { f.cadence = {".."}; });
  EXPECT_NE(m.find("at least one side"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) { f.heading_deg = {"90.."}; });
  EXPECT_NE(m.find("both ends"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) { f.speed = {"1", "2"}; });
  EXPECT_NE(m.find("two targets"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) { f.weights = {"stride=2"}; });
  EXPECT_NE(m.find("no --stride target"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) {
    f.speed = {"1"};
    f.weights = {"speeed=2"};
  });
  EXPECT_NE(m.find("unknown fact 'speeed'"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) {
    f.speed = {"1"};
    f.weights = {"speed=-1"};
  });
  EXPECT_NE(m.find(">= 0"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) { f.gaits = {"trot"}; });
  EXPECT_NE(m.find("'trot'"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) { f.tags = {"=x"}; });
  EXPECT_NE(m.find("--tag '=x'"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) { f.level = "frames"; });
  EXPECT_NE(m.find("--level 'frames'"), std::string::npos) << m;
  m = FlagError([](SearchFlags& f) { f.types = {"a//b"}; });
  EXPECT_NE(m.find("'a//b'"), std::string::npos) << m;
}

// ---------------------------------------------------------------- the command line

using testing::Process;

Process Motionkb(const testing::TempDir& dir, const std::vector<std::string>& args) {
  return testing::RunMotionkb(args, dir);
}

TEST_F(SearchWriteTest, CommandLineSearchShowAnalyzeAndFeet) {
  library_.reset();  // the binary opens the file itself
  Process search =
      Motionkb(dir_, {"query", "search", "--library", path_, "--type", "walk", "--speed", "1.3",
                      "--turn-rate-deg", "0", "--tag", "style=tired", "--limit", "5", "--json"});
  ASSERT_EQ(search.exit_code, 0) << search.err;
  const auto out = nlohmann::json::parse(search.out);
  ASSERT_FALSE(out["hits"].empty());
  for (const auto& hit : out["hits"]) {
    auto info = Library::Open(path_, {.create_if_missing = false, .read_only = true});
    ASSERT_TRUE(info.ok());
    EXPECT_EQ((*info)->FindClip(hit["clip"].get<std::string>())->tags.at("style"), "tired");
  }
  EXPECT_EQ(out["hits"][0]["clip"], "walk-straight-tired");
  EXPECT_TRUE(out["hits"][0]["facts"].contains("turn_rate_deg"));

  // A negative number is a value, not a flag.
  Process right = Motionkb(dir_, {"query", "search", "--library", path_, "--turn-rate-deg", "-30",
                                  "--limit", "1", "--json"});
  ASSERT_EQ(right.exit_code, 0) << right.err;
  EXPECT_EQ(nlohmann::json::parse(right.out)["hits"][0]["clip"], "walk-right-curve");

  Process text = Motionkb(dir_, {"query", "search", "--library", path_, "--type", "walk/back"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("walk-back-brisk"), std::string::npos) << text.out;

  Process bad_range = Motionkb(dir_, {"query", "search", "--library", path_, "--speed", "2..1"});
  EXPECT_EQ(bad_range.exit_code, 1);
  EXPECT_NE(bad_range.err.find("--speed '2..1'"), std::string::npos) << bad_range.err;
  Process bad_gait = Motionkb(dir_, {"query", "search", "--library", path_, "--gait", "trot"});
  EXPECT_EQ(bad_gait.exit_code, 1);
  EXPECT_NE(bad_gait.err.find("'trot'"), std::string::npos) << bad_gait.err;

  Process show = Motionkb(dir_, {"show", "--library", path_, "walk-left-curve"});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NE(show.out.find("gait          walk"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("contacts      L |"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("segments"), std::string::npos) << show.out;
  Process show_json = Motionkb(dir_, {"show", "--library", path_, "walk-back", "--json"});
  ASSERT_EQ(show_json.exit_code, 0) << show_json.err;
  const auto analysis = nlohmann::json::parse(show_json.out)["analysis"];
  EXPECT_EQ(analysis["gait_class"], "walk");
  EXPECT_GT(std::abs(analysis["travel_direction_deg"].get<double>()), 170.0);
  EXPECT_FALSE(analysis["segments"].empty());

  Process analyze = Motionkb(dir_, {"analyze", "--library", path_, "walk-back", "--json"});
  ASSERT_EQ(analyze.exit_code, 0) << analyze.err;
  EXPECT_EQ(nlohmann::json::parse(analyze.out)["clips"][0]["gait_class"], "walk");
  Process unknown = Motionkb(dir_, {"analyze", "--library", path_, "walk-back", "no-such-clip"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("'no-such-clip'"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("nothing was analysed"), std::string::npos) << unknown.err;

  Process feet = Motionkb(dir_, {"feet", "--library", path_, "walk-back", "--json"});
  ASSERT_EQ(feet.exit_code, 0) << feet.err;
  EXPECT_EQ(nlohmann::json::parse(feet.out)["left_foot"], "LeftFoot");
  Process bad_joint = Motionkb(dir_, {"feet", "--library", path_, "walk-back", "--left-foot",
                                      "LeftFoot", "--right-foot", "RightHoof"});
  EXPECT_EQ(bad_joint.exit_code, 1);
  EXPECT_NE(bad_joint.err.find("'RightHoof'"), std::string::npos) << bad_joint.err;
  Process set = Motionkb(dir_, {"feet", "--library", path_, "walk-back", "--left-foot", "LeftFoot",
                                "--right-foot", "RightFoot"});
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_NE(set.out.find("re-analysed 7 clips"), std::string::npos) << set.out;
  Process no_skeleton = Motionkb(dir_, {"feet", "--library", path_, "nobody"});
  EXPECT_EQ(no_skeleton.exit_code, 1);
  EXPECT_NE(no_skeleton.err.find("'nobody'"), std::string::npos) << no_skeleton.err;
}

}  // namespace
}  // namespace motionkb
