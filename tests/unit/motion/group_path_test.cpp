// Group paths: normalization and the ancestor relation.
#include "motion/group_path.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace motionkb {
namespace {

// The normalized path, or "<error: ...>" so that failures print what went wrong.
std::string Normalized(std::string_view path) {
  auto result = NormalizeGroupPath(path);
  if (!result.ok()) return "<error: " + result.status().ToString() + ">";
  return *result;
}

void ExpectRejected(std::string_view path) {
  auto result = NormalizeGroupPath(path);
  ASSERT_FALSE(result.ok()) << "'" << path << "' was accepted as '" << *result << "'";
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
}

TEST(GroupPathTest, NormalizeTrimsSlashesAndSpace) {
  EXPECT_EQ(Normalized("/a/b/"), "a/b");
  EXPECT_EQ(Normalized("a/b"), "a/b");
  EXPECT_EQ(Normalized("///locomotion/walk"), "locomotion/walk");
  EXPECT_EQ(Normalized("  walk/back \t"), "walk/back");
  EXPECT_EQ(Normalized("walk"), "walk");
  EXPECT_EQ(Normalized("a b/c-d_e.f"), "a b/c-d_e.f");  // inner space and dots are fine
  EXPECT_EQ(Normalized("..."), "...");                  // only "." and ".." are reserved
}

TEST(GroupPathTest, NormalizeAcceptsTheTopLevel) {
  EXPECT_EQ(Normalized(""), "");
  EXPECT_EQ(Normalized("/"), "");
  EXPECT_EQ(Normalized(" / "), "");
}

TEST(GroupPathTest, NormalizeRejectsEmptySegments) {
  ExpectRejected("a//b");
  ExpectRejected("/a//b/");
  ExpectRejected("a/b//c");
}

TEST(GroupPathTest, NormalizeRejectsDotSegments) {
  ExpectRejected("..");
  ExpectRejected("a/../b");
  ExpectRejected("a/..");
  ExpectRejected(".");
  ExpectRejected("a/./b");
}

TEST(GroupPathTest, NormalizeRejectsControlCharacters) {
  ExpectRejected("a\nb");
  ExpectRejected("walk/ba\tck");
  ExpectRejected(std::string_view("a\0b", 3));
  ExpectRejected("a/\x1b[31m");
  ExpectRejected("a\x7f");
}

TEST(GroupPathTest, Prefixes) {
  EXPECT_EQ(GroupPathPrefixes("a/b/c"), (std::vector<std::string>{"a", "a/b", "a/b/c"}));
  EXPECT_EQ(GroupPathPrefixes("walk"), (std::vector<std::string>{"walk"}));
  EXPECT_EQ(GroupPathPrefixes(""), (std::vector<std::string>{}));
  EXPECT_EQ(GroupPathPrefixes("loco/walk"), (std::vector<std::string>{"loco", "loco/walk"}));
}

TEST(GroupPathTest, Parent) {
  EXPECT_EQ(GroupParent("a/b/c"), "a/b");
  EXPECT_EQ(GroupParent("a/b"), "a");
  EXPECT_EQ(GroupParent("a"), "");
  EXPECT_EQ(GroupParent(""), "");
}

TEST(GroupPathTest, IsWithin) {
  EXPECT_TRUE(GroupIsWithin("walk", "walk"));
  EXPECT_TRUE(GroupIsWithin("walk/back", "walk"));
  EXPECT_TRUE(GroupIsWithin("walk/back/slow", "walk"));
  EXPECT_TRUE(GroupIsWithin("walk/back/slow", "walk/back"));
  EXPECT_FALSE(GroupIsWithin("walker", "walk"));
  EXPECT_FALSE(GroupIsWithin("walker/back", "walk"));
  EXPECT_FALSE(GroupIsWithin("walk", "walk/back"));  // a parent is not within its child
  EXPECT_FALSE(GroupIsWithin("wal", "walk"));
  EXPECT_FALSE(GroupIsWithin("run", "walk"));
  EXPECT_FALSE(GroupIsWithin("", "walk"));
  EXPECT_FALSE(GroupIsWithin("loco/walk", "walk"));  // a segment in the middle does not count
}

TEST(GroupPathTest, EverythingIsWithinTheTopLevel) {
  for (const char* path : {"", "walk", "walk/back", "a/b/c/d"}) {
    EXPECT_TRUE(GroupIsWithin(path, "")) << path;
  }
}

}  // namespace
}  // namespace motionkb
