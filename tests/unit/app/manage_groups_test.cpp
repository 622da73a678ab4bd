// app/manage_groups.h over a real library file: the listing and its JSON, making a group with
// a description, removing groups, moving and renaming clips, removing clips all or none.

#include "app/manage_groups.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/small_library.h"

namespace motionkb {
namespace {

using nlohmann::json;
using ManageGroupsTest = testing::SmallLibraryTest;

TEST_F(ManageGroupsTest, TheListingAndItsJsonCountTheSubtree) {
  auto listing = ListLibrary(*library_, "moves", true);
  ASSERT_TRUE(listing.ok()) << listing.status().ToString();
  EXPECT_EQ(listing->tree.clips, 2);
  EXPECT_EQ(listing->clips.size(), 2u);
  EXPECT_EQ(listing->skeletons, 1u);
  const json view = LibraryListingJson(*listing);
  EXPECT_EQ(view["path"], "moves");
  EXPECT_EQ(view["children"].size(), 2u);
  EXPECT_EQ(view["children"][0]["name"], "run");  // sorted by name
  EXPECT_EQ(view["clip_list"].size(), 2u);
  EXPECT_EQ(view["clip_list"][0]["tags"]["style"], "plain");
  EXPECT_EQ(view["skeletons"], 1);
  // Without clips asked for, none are read.
  auto tree_only = ListLibrary(*library_, "", false);
  ASSERT_TRUE(tree_only.ok());
  EXPECT_TRUE(tree_only->clips.empty());
  EXPECT_EQ(tree_only->tree.clips, 2);
  auto unknown = ListLibrary(*library_, "nowhere", false);
  EXPECT_EQ(unknown.status().code(), StatusCode::kNotFound);
  EXPECT_NE(unknown.status().message().find("nowhere"), std::string::npos)
      << unknown.status().message();
}

TEST_F(ManageGroupsTest, PutGroupCreatesOnceAndSetsTheDescription) {
  auto created = PutGroup(*library_, "/kicks/high/", std::string("high kicks"));
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  EXPECT_TRUE(created->created);
  EXPECT_EQ(created->tree.path, "kicks/high");
  EXPECT_EQ(created->tree.description, "high kicks");
  // Again: it exists, keeps its description when none is given, and takes a new one.
  auto again = PutGroup(*library_, "kicks/high", std::nullopt);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_FALSE(again->created);
  EXPECT_EQ(again->tree.description, "high kicks");
  auto moves = PutGroup(*library_, "moves", std::string("everything that moves"));
  ASSERT_TRUE(moves.ok());
  EXPECT_FALSE(moves->created);
  EXPECT_EQ(moves->tree.clips, 2) << "an existing group keeps its clips";
}

TEST_F(ManageGroupsTest, PutGroupRefusesTheTopLevelAndMalformedPaths) {
  auto top = PutGroup(*library_, "/", std::nullopt);
  EXPECT_EQ(top.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(top.status().message(), "the top-level group always exists");
  auto malformed = PutGroup(*library_, "a//b", std::nullopt);
  EXPECT_EQ(malformed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(library_->GroupTree("a").ok()) << "nothing was made";
}

TEST_F(ManageGroupsTest, RemoveGroupTakesOnlyAnEmptyOne) {
  ASSERT_TRUE(PutGroup(*library_, "empty", std::nullopt).ok());
  EXPECT_TRUE(RemoveGroup(*library_, "empty").ok());
  EXPECT_EQ(library_->GroupTree("empty").status().code(), StatusCode::kNotFound);
  Status full = RemoveGroup(*library_, "moves/walk");
  EXPECT_FALSE(full.ok());
  EXPECT_TRUE(library_->GroupTree("moves/walk").ok());
  EXPECT_EQ(RemoveGroup(*library_, "nowhere").code(), StatusCode::kNotFound);
}

TEST_F(ManageGroupsTest, MoveClipMovesAndRenamesAllOrNothing) {
  auto moved = MoveClip(*library_, "walk", "/slow/", "stroll");
  ASSERT_TRUE(moved.ok()) << moved.status().ToString();
  EXPECT_EQ(moved->group, "slow");
  EXPECT_EQ(moved->name, "stroll");
  EXPECT_EQ(library_->FindClip("walk").status().code(), StatusCode::kNotFound);
  // A name another clip has: the move is undone too.
  auto taken = MoveClip(*library_, "stroll", "elsewhere", "jog");
  EXPECT_FALSE(taken.ok());
  EXPECT_EQ(Clip("stroll").group, "slow");
  auto unknown = MoveClip(*library_, "nope", "slow", "");
  EXPECT_EQ(unknown.status().code(), StatusCode::kNotFound);
  EXPECT_NE(unknown.status().message().find("'nope'"), std::string::npos);
}

TEST_F(ManageGroupsTest, RemoveClipsIsAllOrNone) {
  Status missing = RemoveClips(*library_, {"walk", "nope"});
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.message(), "clip 'nope' does not exist; nothing was removed");
  EXPECT_TRUE(library_->FindClip("walk").ok()) << "nothing was removed";
  EXPECT_TRUE(RemoveClips(*library_, {"walk", "jog"}).ok());
  auto listing = ListLibrary(*library_, "", true);
  ASSERT_TRUE(listing.ok());
  EXPECT_TRUE(listing->clips.empty());
}

}  // namespace
}  // namespace motionkb
