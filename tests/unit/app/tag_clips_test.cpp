// app/tag_clips.h: reading "key=value" tags and setting and removing them on a stored clip.

#include "app/tag_clips.h"

#include <gtest/gtest.h>

#include "tests/support/small_library.h"

namespace motionkb {
namespace {

using TagClipsTest = testing::SmallLibraryTest;

TEST(ParseTag, KeyValueOrABareKey) {
  auto tag = ParseTag("mood=tired=very");
  ASSERT_TRUE(tag.ok());
  EXPECT_EQ(tag->first, "mood");
  EXPECT_EQ(tag->second, "tired=very") << "only the first '=' splits";
  auto bare = ParseTag("loop");
  ASSERT_TRUE(bare.ok());
  EXPECT_EQ(bare->second, "");
  auto keyless = ParseTag("=x");
  EXPECT_EQ(keyless.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(keyless.status().message(), "tag '=x' has no key (use key=value)");
  auto tags = ParseTags({"a=1", "b", "a=2"});
  ASSERT_TRUE(tags.ok());
  EXPECT_EQ(*tags, (std::map<std::string, std::string>{{"a", "2"}, {"b", ""}}));
  EXPECT_FALSE(ParseTags({"a=1", "=2"}).ok());
}

TEST_F(TagClipsTest, SetsThenRemovesAndAnswersTheStoredTags) {
  auto after = TagClip(*library_, "walk", {{"mood", "tired"}, {"take", "3"}}, {"style", "take"});
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  EXPECT_EQ(after->tags, (std::map<std::string, std::string>{{"mood", "tired"}}));
  EXPECT_EQ(Clip("walk").tags, after->tags);
  EXPECT_EQ(Clip("jog").tags.at("style"), "plain") << "the other clip keeps its tags";
  auto unknown = TagClip(*library_, "nope", {{"a", "b"}}, {});
  EXPECT_EQ(unknown.status().code(), StatusCode::kNotFound);
  EXPECT_NE(unknown.status().message().find("'nope'"), std::string::npos);
}

}  // namespace
}  // namespace motionkb
