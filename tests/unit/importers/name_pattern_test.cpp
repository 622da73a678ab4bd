// File-name patterns: captures into group, name and tags; literal braces; pattern errors.

#include "importers/name_pattern.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

namespace motionkb {
namespace {

using Tags = std::map<std::string, std::string>;

NamePattern ParseOrDie(std::string_view text) {
  auto pattern = NamePattern::Parse(text);
  EXPECT_TRUE(pattern.ok()) << pattern.status().ToString();
  return pattern.ok() ? *pattern : *NamePattern::Parse("{name}");
}

// Expects Parse(text) to fail with exactly `message`.
void ExpectPatternError(std::string_view text, const std::string& message) {
  SCOPED_TRACE(std::string(text));
  auto pattern = NamePattern::Parse(text);
  ASSERT_FALSE(pattern.ok());
  EXPECT_EQ(pattern.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(pattern.status().message(), message);
}

TEST(NamePatternTest, GroupAndTagFromTheDocumentedExample) {
  const NamePattern pattern = ParseOrDie("dataset-1_{group}_{style}_{_}");
  EXPECT_EQ(pattern.text(), "dataset-1_{group}_{style}_{_}");
  auto match = pattern.Match("dataset-1_walk-back_tired_001");
  ASSERT_TRUE(match.has_value());
  EXPECT_EQ(match->group, "walk-back");
  EXPECT_EQ(match->tags, (Tags{{"style", "tired"}}));  // {_} is matched but makes no tag
  EXPECT_FALSE(match->name.has_value());
}

TEST(NamePatternTest, CapturesTakeTheShortestTextThatLetsTheRestMatch) {
  const NamePattern pattern = ParseOrDie("{group}_{style}_{_}");
  auto match = pattern.Match("walk_old_man_001");
  ASSERT_TRUE(match.has_value());
  EXPECT_EQ(match->group, "walk");
  EXPECT_EQ(match->tags, (Tags{{"style", "old"}}));  // {_} takes "man_001"

  // The last capture takes everything that is left.
  auto tail = ParseOrDie("{group}-{take}").Match("run-01-b");
  ASSERT_TRUE(tail.has_value());
  EXPECT_EQ(tail->group, "run");
  EXPECT_EQ(tail->tags, (Tags{{"take", "01-b"}}));
}

TEST(NamePatternTest, RepeatedGroupCapturesJoinWithSlash) {
  auto match = ParseOrDie("{group}_{group}_{group}-{_}").Match("locomotion_walk_back-take2");
  ASSERT_TRUE(match.has_value());
  EXPECT_EQ(match->group, "locomotion/walk/back");
  EXPECT_TRUE(match->tags.empty());
}

TEST(NamePatternTest, NameCaptureSetsTheClipName) {
  auto match = ParseOrDie("{group}__{name}").Match("dance__salsa_03");
  ASSERT_TRUE(match.has_value());
  EXPECT_EQ(match->group, "dance");
  ASSERT_TRUE(match->name.has_value());
  EXPECT_EQ(*match->name, "salsa_03");

  auto no_group = ParseOrDie("take {name}").Match("take 7");
  ASSERT_TRUE(no_group.has_value());
  EXPECT_EQ(no_group->group, "");
  EXPECT_EQ(no_group->name, std::optional<std::string>("7"));
}

TEST(NamePatternTest, NoMatchGivesNullopt) {
  const NamePattern pattern = ParseOrDie("dataset-1_{group}_{style}_{_}");
  EXPECT_FALSE(pattern.Match("dataset-2_walk_tired_001").has_value());   // literal differs
  EXPECT_FALSE(pattern.Match("dataset-1_walk_tired").has_value());       // a capture is missing
  EXPECT_FALSE(pattern.Match("dataset-1__tired_001").has_value());       // captures are non-empty
  EXPECT_FALSE(pattern.Match("xdataset-1_walk_tired_001").has_value());  // whole stem only
  EXPECT_FALSE(pattern.Match("").has_value());
  EXPECT_FALSE(ParseOrDie("{style}_v2").Match("tired_v2x").has_value());  // trailing literal
  EXPECT_FALSE(ParseOrDie("walk").Match("walking").has_value());
  EXPECT_TRUE(ParseOrDie("walk").Match("walk").has_value());
}

TEST(NamePatternTest, DoubledBracesAreLiteralBraces) {
  const NamePattern pattern = ParseOrDie("x{{{group}}}_{{y}}");
  auto match = pattern.Match("x{walk}_{y}");
  ASSERT_TRUE(match.has_value());
  EXPECT_EQ(match->group, "walk");
  EXPECT_TRUE(match->tags.empty());
  EXPECT_FALSE(pattern.Match("xwalk_y").has_value());

  // "{{group}}" is the literal text "{group}", not a capture.
  const NamePattern literal = ParseOrDie("{{group}}");
  EXPECT_FALSE(literal.Match("walk").has_value());
  auto exact = literal.Match("{group}");
  ASSERT_TRUE(exact.has_value());
  EXPECT_EQ(exact->group, "");
}

TEST(NamePatternTest, FieldNamesMayUseLettersDigitsUnderscoreDashAndDot) {
  auto match = ParseOrDie("{take_2}.{a-b}.{v.1}").Match("x.y.z");
  ASSERT_TRUE(match.has_value());
  EXPECT_EQ(match->tags, (Tags{{"take_2", "x"}, {"a-b", "y"}, {"v.1", "z"}}));
}

TEST(NamePatternTest, ErrorsNameThePatternAndWhatIsWrong) {
  ExpectPatternError("walk_{group", "name pattern 'walk_{group': '{' at 6 is not closed");
  ExpectPatternError("a{}b", "name pattern 'a{}b': empty field '{}' at 2");
  ExpectPatternError(
      "{a}{b}", "name pattern '{a}{b}': captures '{a}' and '{b}' need literal text between them");
  ExpectPatternError("x_{group}{style}",
                     "name pattern 'x_{group}{style}': captures '{group}' and '{style}' need "
                     "literal text between them");
  ExpectPatternError("walk}", "name pattern 'walk}': '}' at 5 has no '{' (write '}}' for a brace)");
  ExpectPatternError("{group}_}",
                     "name pattern '{group}_}': '}' at 9 has no '{' (write '}}' for a brace)");
  ExpectPatternError(
      "{a b}",
      "name pattern '{a b}': field '{a b}' may only use letters, digits, '_', '-' and '.'");
  ExpectPatternError("{gr/oup}_x",
                     "name pattern '{gr/oup}_x': field '{gr/oup}' may only use "
                     "letters, digits, '_', '-' and '.'");
  ExpectPatternError("{name}_{name}", "name pattern '{name}_{name}': {name} appears twice");
  ExpectPatternError("", "name pattern '': empty pattern");
}

}  // namespace
}  // namespace motionkb
