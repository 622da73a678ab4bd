// The Library methods the service needs: revisions, partial frame reads, paged queries, tokens,
// group descriptions, joint limits. Direct calls, no HTTP.

#include <gtest/gtest.h>

#include "api/service/auth.h"
#include "db/frame_blob.h"
#include "db/library.h"
#include "importers/bvh_reader.h"
#include "tests/support/service_support.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

class ServiceLibraryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto library = Library::Open(temp_.File("lib.mkb"));
    ASSERT_TRUE(library.ok());
    library_ = std::move(library).value();
  }
  Clip Parse(int frames, double marker) {
    BvhReader reader;
    auto motion = reader.Parse(testing::MarkedBvh(frames, marker), "x.bvh");
    EXPECT_TRUE(motion.ok());
    auto skeleton = library_->PutSkeleton(motion->skeleton);
    EXPECT_TRUE(skeleton.ok());
    motion->clip.skeleton_id = *skeleton;
    return motion->clip;
  }
  int64_t Put(const std::string& name, const std::string& group, int frames, double marker) {
    Clip clip = Parse(frames, marker);
    clip.name = name;
    clip.group = group;
    auto id = library_->PutClip(clip);
    EXPECT_TRUE(id.ok()) << id.status().ToString();
    return id.ok() ? *id : 0;
  }
  testing::TempDir temp_;
  std::unique_ptr<Library> library_;
};

TEST_F(ServiceLibraryTest, RevisionsKeepTheOldFramesAndCheckTheExpectedRevision) {
  const int64_t id = Put("a", "g", 10, 1.0);
  EXPECT_EQ(*library_->CurrentRevision(id), 1);
  auto stale = library_->ReviseClip(id, 5, Parse(12, 2.0), "me");
  ASSERT_FALSE(stale.ok());
  EXPECT_EQ(stale.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(*library_->CurrentRevision(id), 1);
  auto next = library_->ReviseClip(id, 1, Parse(12, 2.0), "me");
  ASSERT_TRUE(next.ok()) << next.status().ToString();
  EXPECT_EQ(*next, 2);
  auto clip = library_->ReadClip(id);
  ASSERT_TRUE(clip.ok());
  EXPECT_EQ(clip->frame_count(), 12);
  EXPECT_EQ(clip->group, "g");
  auto revisions = library_->ListRevisions(id);
  ASSERT_EQ(revisions->size(), 2u);
  EXPECT_EQ((*revisions)[0].frame_count, 10);
  EXPECT_TRUE((*revisions)[0].frames_kept);
  EXPECT_FALSE((*revisions)[0].current);
  EXPECT_EQ((*revisions)[1].author, "me");
  EXPECT_TRUE(library_->Check()->ok()) << library_->Check()->problems.front();
  // Removing the clip removes its history.
  ASSERT_TRUE(library_->RemoveClip(id).ok());
  EXPECT_EQ(library_->ListRevisions(id).status().code(), StatusCode::kNotFound);
}

TEST_F(ServiceLibraryTest, FrameBytesAreReadInRangesAndOverrunsAreRefused) {
  const int64_t id = Put("a", "", 4, 1.5);
  std::vector<uint8_t> whole;
  ASSERT_TRUE(library_->ReadFrameBlob(id, whole).ok());
  EXPECT_EQ(whole.size(), FrameBlobSize(4, 3, false));
  std::vector<uint8_t> part(12);
  ASSERT_TRUE(library_->ReadFrameBlobBytes(id, kFrameBlobHeaderBytes + 12, part).ok());
  EXPECT_TRUE(std::equal(part.begin(), part.end(), whole.begin() + kFrameBlobHeaderBytes + 12));
  EXPECT_EQ(library_->ReadFrameBlobBytes(id, whole.size() - 4, part).code(),
            StatusCode::kCorruption);
  EXPECT_EQ(library_->ReadFrameBlobBytes(999, 0, part).code(), StatusCode::kNotFound);
}

TEST_F(ServiceLibraryTest, QueryClipsPagesByIdAndFilters) {
  Put("walk_1", "loco/walk", 3, 1);
  Put("walk_2", "loco/walk", 3, 1);
  Put("run_1", "loco/run", 3, 1);
  Put("wave", "gesture", 3, 1);
  ASSERT_TRUE(library_->UpdateTags(2, {{"style", "tired"}}, {}).ok());
  auto query = [](std::string group, int64_t after, int limit) {
    ClipQuery q;
    q.group = std::move(group);
    q.after_id = after;
    q.limit = limit;
    return q;
  };
  auto page = library_->QueryClips(query("loco", 0, 2));
  ASSERT_EQ(page->size(), 2u);
  auto rest = library_->QueryClips(query("loco", page->back().id, 2));
  ASSERT_EQ(rest->size(), 1u);
  EXPECT_EQ(rest->front().name, "run_1");
  ClipQuery with_key = query("", 0, 50);
  with_key.tags = {{"style", std::nullopt}};
  auto tagged = library_->QueryClips(with_key);
  ASSERT_EQ(tagged->size(), 1u);
  EXPECT_EQ(tagged->front().tags.at("style"), "tired");
  ClipQuery with_value = query("", 0, 50);
  with_value.tags = {{"style", "fresh"}};
  EXPECT_TRUE(library_->QueryClips(with_value)->empty());
  ClipQuery text = query("", 0, 50);
  text.text = "WAL";
  EXPECT_EQ(library_->QueryClips(text)->size(), 2u);
  EXPECT_FALSE(library_->QueryClips(query("a//b", 0, 50)).ok());
}

TEST_F(ServiceLibraryTest, TokensAreStoredByHashOnly) {
  auto token = NewToken();
  ASSERT_TRUE(token.ok());
  EXPECT_EQ(token->size(), 4u + 43u);
  EXPECT_NE(*token, *NewToken());
  const std::string hash = HashToken(*token);
  EXPECT_EQ(hash.rfind("sha256:", 0), 0u);
  EXPECT_EQ(HashToken("abc"),
            "sha256:ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  auto id = library_->AddToken("ci", "author", hash);
  ASSERT_TRUE(id.ok());
  EXPECT_EQ(library_->FindToken(hash)->role, "author");
  EXPECT_FALSE(library_->AddToken("x", "root", HashToken("y")).ok());
  EXPECT_FALSE(library_->AddToken("x", "reader", *token).ok()) << "a plain token is refused";
  ASSERT_TRUE(library_->RemoveToken(*id).ok());
  EXPECT_EQ(library_->FindToken(hash).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(library_->RemoveToken(*id).code(), StatusCode::kNotFound);

  auto parsed = ParseTokensFile("# comment\n\n" + hash + " admin ops team\n", "t");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  ASSERT_EQ(parsed->size(), 1u);
  EXPECT_EQ((*parsed)[0].role, Role::kAdmin);
  EXPECT_EQ((*parsed)[0].name, "ops team");
  auto bad = ParseTokensFile(hash + " root\n", "tokens.txt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("tokens.txt:1:"), std::string::npos);
}

TEST_F(ServiceLibraryTest, GroupDescriptionsAndJointLimitsChangeAllOrNothing) {
  Put("a", "dance/salsa", 3, 1);
  ASSERT_TRUE(library_->SetGroupDescription("dance", "all dances").ok());
  EXPECT_EQ(library_->GroupTree("dance")->description, "all dances");
  EXPECT_EQ(library_->SetGroupDescription("nope", "x").code(), StatusCode::kNotFound);
  JointLimits limits;
  limits.min = {-1, -1, -1};
  limits.max = {1, 1, 1};
  JointLimits inverted = limits;
  inverted.min[2] = 2;
  EXPECT_EQ(library_->SetJointLimits(1, {{"Spine", limits}, {"LeftLeg", inverted}}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(library_->SetJointLimits(1, {{"Spine", limits}, {"Nope", limits}}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_FALSE(library_->GetSkeleton(1)->joints[1].limits.has_value());
  ASSERT_TRUE(library_->SetJointLimits(1, {{"Spine", limits}}).ok());
  EXPECT_FLOAT_EQ(library_->GetSkeleton(1)->joints[1].limits->max[0], 1.0f);
  ASSERT_TRUE(library_->SetJointLimits(1, {{"Spine", std::nullopt}}).ok());
  EXPECT_FALSE(library_->GetSkeleton(1)->joints[1].limits.has_value());
  auto counts = library_->Counts();
  EXPECT_EQ(counts->clips, 1);
  EXPECT_EQ(counts->groups, 2);
  EXPECT_EQ(counts->frames, 3);
}

}  // namespace
}  // namespace motionkb
