// app/search_library.h: the settings both shells read a search into, the query built from
// them (units, types, level), and the search run over a real library's index.

#include "app/search_library.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "base/angles.h"
#include "tests/support/small_library.h"

namespace motionkb {
namespace {

using nlohmann::json;
using SearchLibraryTest = testing::SmallLibraryTest;

FactSettings Target(double value, double weight = 1.0) {
  FactSettings setting;
  setting.target = value;
  setting.weight = weight;
  return setting;
}

FactSettings Range(std::optional<double> min, std::optional<double> max) {
  FactSettings setting;
  setting.min = min;
  setting.max = max;
  return setting;
}

TEST(BuildSearchQuery, DegreesBecomeRadiansAndTypesAreNormalised) {
  SearchSettings settings;
  settings.types = {"/moves/walk/"};
  settings.facts[static_cast<size_t>(Fact::kSpeed)] = Target(1.3, 2.0);
  settings.facts[static_cast<size_t>(Fact::kTurnRate)] = Target(-40.0);
  settings.facts[static_cast<size_t>(Fact::kTravelHeading)] = Range(170.0, -170.0);
  settings.facts[static_cast<size_t>(Fact::kStride)] = Range(0.5, std::nullopt);
  settings.level = SearchLevel::kSegments;
  settings.limit = 3;
  auto query = BuildSearchQuery(settings);
  ASSERT_TRUE(query.ok()) << query.status().ToString();
  EXPECT_EQ(query->types, (std::vector<std::string>{"moves/walk"}));
  ASSERT_EQ(query->targets.size(), 2u);
  EXPECT_EQ(query->targets[0].fact, Fact::kSpeed);
  EXPECT_DOUBLE_EQ(query->targets[0].value, 1.3) << "a speed stays in m/s";
  EXPECT_DOUBLE_EQ(query->targets[0].weight, 2.0);
  EXPECT_NEAR(query->targets[1].value, -40.0 * kDeg, 1e-12);
  const auto& heading = query->ranges[static_cast<size_t>(Fact::kTravelHeading)];
  ASSERT_TRUE(heading.has_value());
  EXPECT_NEAR(heading->lo, 170.0 * kDeg, 1e-12);
  EXPECT_NEAR(heading->hi, -170.0 * kDeg, 1e-12) << "an arc may wrap";
  const auto& stride = query->ranges[static_cast<size_t>(Fact::kStride)];
  ASSERT_TRUE(stride.has_value());
  EXPECT_DOUBLE_EQ(stride->lo, 0.5);
  EXPECT_TRUE(std::isinf(stride->hi)) << "an open end stays open";
  EXPECT_FALSE(query->ranges[static_cast<size_t>(Fact::kCadence)].has_value());
  EXPECT_EQ(query->level, SearchLevel::kSegments);
  EXPECT_EQ(query->limit, 3);
}

TEST(BuildSearchQuery, BadSettingsNameWhatIsWrong) {
  SearchSettings bad_type;
  bad_type.types = {"a//b"};
  auto type = BuildSearchQuery(bad_type);
  EXPECT_EQ(type.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(type.status().message().find("type 'a//b'"), std::string::npos)
      << type.status().message();
  SearchSettings empty_range;
  empty_range.facts[static_cast<size_t>(Fact::kSpeed)] = Range(2.0, 1.0);
  auto range = BuildSearchQuery(empty_range);
  EXPECT_EQ(range.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(range.status().message().find("speed"), std::string::npos) << range.status().message();
  SearchSettings open_arc;
  open_arc.facts[static_cast<size_t>(Fact::kTravelDirection)] = Range(90.0, std::nullopt);
  EXPECT_NE(BuildSearchQuery(open_arc).status().message().find("both ends"), std::string::npos);
  SearchSettings no_limit;
  no_limit.limit = 0;
  EXPECT_EQ(BuildSearchQuery(no_limit).status().code(), StatusCode::kInvalidArgument);
}

TEST(SearchLevelFromName, TheThreeLevelsAndNothingElse) {
  EXPECT_EQ(SearchLevelFromName("clips"), SearchLevel::kClips);
  EXPECT_EQ(SearchLevelFromName("segments"), SearchLevel::kSegments);
  EXPECT_EQ(SearchLevelFromName("all"), SearchLevel::kAll);
  EXPECT_EQ(SearchLevelFromName("frames"), std::nullopt);
  EXPECT_EQ(SearchLevelFromName("Clips"), std::nullopt);
  EXPECT_TRUE(FactInDegrees(Fact::kTurnRate));
  EXPECT_TRUE(FactInDegrees(Fact::kTravelHeading));
  EXPECT_FALSE(FactInDegrees(Fact::kSpeed));
}

TEST_F(SearchLibraryTest, FindsByTypeAndAnswersTheSameJsonForBothShells) {
  auto index = ClipIndex::Load(*library_);
  ASSERT_TRUE(index.ok()) << index.status().ToString();
  SearchSettings settings;
  settings.types = {"run"};
  auto query = BuildSearchQuery(settings);
  ASSERT_TRUE(query.ok());
  // The service's way (the index alone) and the CLI's (with the library) agree.
  auto alone = SearchLibrary(nullptr, *index, *query);
  auto with_library = SearchLibrary(library_.get(), *index, *query);
  ASSERT_TRUE(alone.ok()) << alone.status().ToString();
  ASSERT_TRUE(with_library.ok()) << with_library.status().ToString();
  const json view = SearchAnswerJson(*alone);
  EXPECT_EQ(view, SearchAnswerJson(*with_library));
  ASSERT_EQ(view["hits"].size(), 1u) << view;
  EXPECT_EQ(view["hits"][0]["clip"], "jog");
  EXPECT_EQ(view["hits"][0]["rank"], 1);
  EXPECT_EQ(view["matched"], 1);
  EXPECT_EQ(view["entries"], index->entry_count());
  EXPECT_FALSE(alone->no_type_known);
}

TEST_F(SearchLibraryTest, AnUnknownTypeOrTextWithoutALibraryIsSaid) {
  auto index = ClipIndex::Load(*library_);
  ASSERT_TRUE(index.ok()) << index.status().ToString();
  SearchSettings typo;
  typo.types = {"wlak"};
  auto query = BuildSearchQuery(typo);
  ASSERT_TRUE(query.ok());
  auto answer = SearchLibrary(nullptr, *index, *query);
  ASSERT_TRUE(answer.ok()) << answer.status().ToString();
  EXPECT_TRUE(answer->no_type_known);
  EXPECT_TRUE(answer->result.hits.empty());
  ASSERT_EQ(answer->result.unknown_types.size(), 1u);
  EXPECT_EQ(answer->result.unknown_types[0].nearest.front(), "moves/walk");
  // One known type of two: not a failure.
  typo.types = {"wlak", "walk"};
  auto half = SearchLibrary(nullptr, *index, *BuildSearchQuery(typo));
  ASSERT_TRUE(half.ok());
  EXPECT_FALSE(half->no_type_known);
  EXPECT_EQ(half->result.hits.size(), 1u);

  SearchSettings text;
  text.text = "walk";
  auto with_text = BuildSearchQuery(text);
  ASSERT_TRUE(with_text.ok());
  auto refused = SearchLibrary(nullptr, *index, *with_text);
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  auto found = SearchLibrary(library_.get(), *index, *with_text);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  ASSERT_EQ(found->result.hits.size(), 1u);
  EXPECT_EQ(found->result.hits[0].clip_name, "walk");
}

}  // namespace
}  // namespace motionkb
