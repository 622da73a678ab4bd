// Keyframe clips in the library (schema migration 4): keys stored beside the baked frames,
// read back exactly, dropped when dense frames replace them, checked, and migrated from v3;
// keys clamped into joint limits re-bake to their stored frames.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <glm/gtc/quaternion.hpp>
#include <memory>
#include <numbers>
#include <string>

#include "db/library.h"
#include "db/library_schema.h"
#include "motion/joint_limits.h"
#include "motion/keyframe_clip.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using testing::ExpectSameBits;

// A plain SQLite connection for looking inside and tampering.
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
  void Exec(std::string_view sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, std::string(sql).c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      ADD_FAILURE() << sql << ": " << (error ? error : "?");
    }
    sqlite3_free(error);
  }

 private:
  sqlite3* db_ = nullptr;
};

Skeleton Chain(int joints) {
  Skeleton skeleton;
  skeleton.name = "chain";
  for (int j = 0; j < joints; ++j) {
    std::string name = "J";
    name += std::to_string(j);  // not "J" + ...: GCC 12 -O3 warns falsely (bug 105651)
    skeleton.joints.push_back(
        {name, j - 1, j == 0 ? glm::vec3(0, 1, 0) : glm::vec3(0, 0.1f, 0), std::nullopt});
  }
  return skeleton;
}

KeyframeClip Keys(int64_t skeleton_id, int joints, const std::string& name, float amplitude) {
  KeyframeClip keys;
  keys.name = name;
  keys.group = "authored";
  keys.skeleton_id = skeleton_id;
  keys.fps = 24.0;
  keys.duration = 1.5;
  keys.loop = false;
  keys.tags = {{"author", "test"}};
  keys.description = "wave " + name;
  keys.rotation_keys.resize(joints);
  for (int j = 0; j < joints; ++j) {
    for (double t : {0.0, 0.4, 0.7, 1.5}) {
      const float a = amplitude * std::sin(static_cast<float>(3 * t + j));
      keys.rotation_keys[j].push_back({t, glm::angleAxis(a, glm::vec3(1, 0, 0))});
    }
  }
  keys.root_keys = {{0.0, {0, 1, 0}}, {0.75, {0.1f, 1.02f, 0.6f}}, {1.5, {0, 1, 1.2f}}};
  return keys;
}

class LibraryKeysTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = dir_.File("keys.mkb");
    auto library = Library::Open(path_);
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    library_ = std::move(library).value();
    auto id = library_->PutSkeleton(Chain(4));
    ASSERT_TRUE(id.ok()) << id.status().ToString();
    skeleton_id_ = *id;
  }
  int64_t KeyRows() {
    RawDb raw(path_);
    return raw.Int("SELECT count(*) FROM clip_keys");
  }

  testing::TempDir dir_;
  std::string path_;
  std::unique_ptr<Library> library_;
  int64_t skeleton_id_ = 0;
};

TEST_F(LibraryKeysTest, KeysReadBackExactlyBesideTheBakedFrames) {
  const KeyframeClip keys = Keys(skeleton_id_, 4, "wave", 0.6f);
  auto id = library_->PutKeyframeClip(keys);
  ASSERT_TRUE(id.ok()) << id.status().ToString();
  auto back = library_->GetKeyframeClip(*id);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->name, keys.name);
  EXPECT_EQ(back->group, keys.group);
  EXPECT_EQ(back->skeleton_id, skeleton_id_);
  EXPECT_EQ(back->tags, keys.tags);
  EXPECT_EQ(back->description, keys.description);
  EXPECT_EQ(back->fps, keys.fps);
  EXPECT_EQ(back->duration, keys.duration);
  EXPECT_EQ(back->loop, keys.loop);
  ASSERT_EQ(back->root_keys.size(), keys.root_keys.size());
  for (size_t i = 0; i < keys.root_keys.size(); ++i) {
    EXPECT_EQ(back->root_keys[i].time, keys.root_keys[i].time);
    EXPECT_EQ(back->root_keys[i].position, keys.root_keys[i].position);
  }
  ASSERT_EQ(back->rotation_keys.size(), keys.rotation_keys.size());
  for (size_t j = 0; j < keys.rotation_keys.size(); ++j) {
    ASSERT_EQ(back->rotation_keys[j].size(), keys.rotation_keys[j].size());
    for (size_t i = 0; i < keys.rotation_keys[j].size(); ++i) {
      EXPECT_EQ(back->rotation_keys[j][i].time, keys.rotation_keys[j][i].time);
      EXPECT_EQ(back->rotation_keys[j][i].rotation, keys.rotation_keys[j][i].rotation);
    }
  }
  // The stored frames are the bake of the keys, bit for bit.
  auto skeleton = library_->GetSkeleton(skeleton_id_);
  ASSERT_TRUE(skeleton.ok());
  auto baked = BakeKeyframeClip(keys, *skeleton);
  ASSERT_TRUE(baked.ok());
  auto frames = library_->ReadClip(*id);
  ASSERT_TRUE(frames.ok());
  ExpectSameBits(frames->rotations, baked->rotations, "rotations");
  ExpectSameBits(frames->root_positions, baked->root_positions, "root positions");
  auto check = library_->Check();
  ASSERT_TRUE(check.ok());
  EXPECT_TRUE(check->ok()) << check->problems.front();
}

TEST_F(LibraryKeysTest, DenseClipsHaveNoKeysAndDenseWritesDropStaleKeys) {
  auto skeleton = library_->GetSkeleton(skeleton_id_);
  ASSERT_TRUE(skeleton.ok());
  auto dense = BakeKeyframeClip(Keys(skeleton_id_, 4, "dense", 0.3f), *skeleton);
  ASSERT_TRUE(dense.ok());
  auto dense_id = library_->PutClip(*dense);
  ASSERT_TRUE(dense_id.ok());
  auto none = library_->GetKeyframeClip(*dense_id);
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_NE(none.status().message().find("'dense'"), std::string::npos);
  EXPECT_EQ(library_->GetKeyframeClip(9999).status().code(), StatusCode::kNotFound);

  // Revising with dense frames drops the keys.
  auto id = library_->PutKeyframeClip(Keys(skeleton_id_, 4, "revised", 0.5f));
  ASSERT_TRUE(id.ok());
  Clip replacement = *dense;
  replacement.name = "revised";
  auto revision = library_->ReviseClip(*id, 1, replacement, "tester");
  ASSERT_TRUE(revision.ok()) << revision.status().ToString();
  EXPECT_EQ(library_->GetKeyframeClip(*id).status().code(), StatusCode::kNotFound);

  // Replacing by name with dense frames drops them too (a new clip record).
  ASSERT_TRUE(library_->PutKeyframeClip(Keys(skeleton_id_, 4, "replaced", 0.5f)).ok());
  Clip again = *dense;
  again.name = "replaced";
  auto replaced = library_->PutClip(again, {.replace = true});
  ASSERT_TRUE(replaced.ok());
  EXPECT_EQ(library_->GetKeyframeClip(*replaced).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(KeyRows(), 0);

  // Removing a clip removes its keys.
  auto removed = library_->PutKeyframeClip(Keys(skeleton_id_, 4, "removed", 0.5f));
  ASSERT_TRUE(removed.ok());
  EXPECT_EQ(KeyRows(), 1);
  ASSERT_TRUE(library_->RemoveClip(*removed).ok());
  EXPECT_EQ(KeyRows(), 0);
}

TEST_F(LibraryKeysTest, ReviseKeyframeClipStoresNewKeysOrNothing) {
  auto id = library_->PutKeyframeClip(Keys(skeleton_id_, 4, "edit", 0.5f));
  ASSERT_TRUE(id.ok());
  KeyframeClip edited = Keys(skeleton_id_, 4, "ignored name", 0.4f);
  edited.loop = true;
  for (auto& track : edited.rotation_keys) track.back().rotation = track.front().rotation;
  auto revision = library_->ReviseKeyframeClip(*id, 1, edited, "author");
  ASSERT_TRUE(revision.ok()) << revision.status().ToString();
  EXPECT_EQ(*revision, 2);
  auto back = library_->GetKeyframeClip(*id);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->name, "edit");
  EXPECT_TRUE(back->loop);
  EXPECT_EQ(back->rotation_keys[2][1].rotation, edited.rotation_keys[2][1].rotation);
  EXPECT_EQ(back->rotation_keys[2][1].time, edited.rotation_keys[2][1].time);

  // A stale revision number changes nothing.
  KeyframeClip stale = Keys(skeleton_id_, 4, "edit", 0.1f);
  EXPECT_EQ(library_->ReviseKeyframeClip(*id, 1, stale, "author").status().code(),
            StatusCode::kFailedPrecondition);
  // Bad keys store nothing: the error names the joint and key.
  KeyframeClip bad = Keys(skeleton_id_, 4, "edit", 0.1f);
  bad.rotation_keys[3][2].time = bad.rotation_keys[3][1].time;
  auto failed = library_->ReviseKeyframeClip(*id, 2, bad, "author");
  EXPECT_EQ(failed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(failed.status().message().find("joint 'J3' key 2"), std::string::npos)
      << failed.status().message();
  auto still = library_->GetKeyframeClip(*id);
  ASSERT_TRUE(still.ok());
  EXPECT_TRUE(still->loop);
  EXPECT_EQ(*library_->CurrentRevision(*id), 2);

  // A taken name stores neither frames nor keys.
  auto taken = library_->PutKeyframeClip(Keys(skeleton_id_, 4, "edit", 0.2f));
  EXPECT_EQ(taken.status().code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(KeyRows(), 1);
}

TEST_F(LibraryKeysTest, CheckReportsKeysThatDoNotDecode) {
  auto id = library_->PutKeyframeClip(Keys(skeleton_id_, 4, "broken", 0.5f));
  ASSERT_TRUE(id.ok());
  library_.reset();
  {
    RawDb raw(path_);
    raw.Exec("UPDATE clip_keys SET data = substr(data, 1, length(data) - 3)");
  }
  auto library = Library::Open(path_);
  ASSERT_TRUE(library.ok());
  EXPECT_EQ((*library)->GetKeyframeClip(*id).status().code(), StatusCode::kCorruption);
  auto check = (*library)->Check();
  ASSERT_TRUE(check.ok());
  ASSERT_EQ(check->problems.size(), 1u);
  EXPECT_NE(check->problems[0].find("clip 'broken'"), std::string::npos) << check->problems[0];
  {
    RawDb raw(path_);
    raw.Exec("UPDATE clip_keys SET data = x'00'");
  }
  check = (*library)->Check();
  ASSERT_TRUE(check.ok());
  EXPECT_EQ(check->problems.size(), 1u);
}

TEST(LibraryKeysMigrationTest, AVersion3LibraryOpensAndTakesKeys) {
  testing::TempDir dir;
  const std::string path = dir.File("v3.mkb");
  {
    // A version-3 file made by the first three migrations, as an older build wrote it.
    RawDb raw(path);
    raw.Exec(
        "CREATE TABLE schema_version (version INTEGER NOT NULL); "
        "INSERT INTO schema_version VALUES (0);");
    const auto migrations = LibraryMigrations();
    ASSERT_GE(migrations.size(), 4u);
    for (size_t v = 0; v < 3; ++v) raw.Exec(migrations[v]);
    raw.Exec("UPDATE schema_version SET version = 3");
    EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_master WHERE name = 'clip_keys'"), 0);
  }
  auto library = Library::Open(path);
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  EXPECT_EQ((*library)->schema_version(), 4);
  auto skeleton = (*library)->PutSkeleton(Chain(3));
  ASSERT_TRUE(skeleton.ok());
  auto id = (*library)->PutKeyframeClip(Keys(*skeleton, 3, "after", 0.4f));
  ASSERT_TRUE(id.ok()) << id.status().ToString();
  EXPECT_TRUE((*library)->GetKeyframeClip(*id).ok());
}

TEST_F(LibraryKeysTest, ClipsStoredBeforeKeysExistedSurviveTheMigration) {
  auto skeleton = library_->GetSkeleton(skeleton_id_);
  auto dense = BakeKeyframeClip(Keys(skeleton_id_, 4, "old", 0.3f), *skeleton);
  ASSERT_TRUE(dense.ok());
  auto id = library_->PutClip(*dense);
  ASSERT_TRUE(id.ok());
  library_.reset();
  {
    RawDb raw(path_);
    raw.Exec("DROP TABLE clip_keys; UPDATE schema_version SET version = 3;");
  }
  auto library = Library::Open(path_);
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  EXPECT_EQ((*library)->schema_version(), Library::kSchemaVersion);
  auto clip = (*library)->ReadClip(*id);
  ASSERT_TRUE(clip.ok());
  ExpectSameBits(clip->rotations, dense->rotations, "frames survive");
  EXPECT_EQ((*library)->GetKeyframeClip(*id).status().code(), StatusCode::kNotFound);
  auto check = (*library)->Check();
  ASSERT_TRUE(check.ok());
  EXPECT_TRUE(check->ok()) << check->problems.front();
}

TEST_F(LibraryKeysTest, ClampedKeysReBakeToTheirStoredFramesBitForBit) {
  // J1 bends about x within -5..40 degrees; the keys swing it to about 69.
  const float deg = std::numbers::pi_v<float> / 180.0f;
  const JointLimits knee{EulerOrder::kZXY, glm::vec3(-30.0f, -5.0f, -30.0f) * deg,
                         glm::vec3(30.0f, 40.0f, 30.0f) * deg};
  ASSERT_TRUE(library_->SetJointLimits(skeleton_id_, {{"J1", knee}}).ok());
  auto skeleton = library_->GetSkeleton(skeleton_id_);
  ASSERT_TRUE(skeleton.ok());
  KeyframeClip keys = Keys(skeleton_id_, 4, "kick", 1.2f);
  auto raw = BakeKeyframeClip(keys, *skeleton);
  ASSERT_TRUE(raw.ok());
  ASSERT_FALSE(CheckJointLimits(*skeleton, *raw).ok());
  EXPECT_GT(ClampKeysToLimits(*skeleton, keys), 0);
  auto id = library_->PutKeyframeClip(keys);
  ASSERT_TRUE(id.ok()) << id.status().ToString();

  auto back = library_->GetKeyframeClip(*id);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(back->clamp_to_limits);
  for (size_t j = 0; j < keys.rotation_keys.size(); ++j) {
    for (size_t i = 0; i < keys.rotation_keys[j].size(); ++i) {
      EXPECT_EQ(back->rotation_keys[j][i].rotation, keys.rotation_keys[j][i].rotation);
    }
  }
  auto frames = library_->ReadClip(*id);
  ASSERT_TRUE(frames.ok());
  EXPECT_TRUE(CheckJointLimits(*skeleton, *frames).ok());
  auto rebaked = BakeKeyframeClip(*back, *skeleton);
  ASSERT_TRUE(rebaked.ok());
  ExpectSameBits(frames->rotations, rebaked->rotations, "rotations");
  ExpectSameBits(frames->root_positions, rebaked->root_positions, "root positions");
  auto check = library_->Check();
  ASSERT_TRUE(check.ok());
  EXPECT_TRUE(check->ok()) << check->problems.front();

  // A revision of the read-back keys keeps the rule: its frames are its keys' clamped bake.
  KeyframeClip edited = *back;
  edited.rotation_keys[1][1].rotation = glm::angleAxis(1.3f, glm::vec3(1, 0, 0));
  ASSERT_TRUE(library_->ReviseKeyframeClip(*id, 1, edited, "author").ok());
  auto revised = library_->ReadClip(*id);
  auto revised_keys = library_->GetKeyframeClip(*id);
  ASSERT_TRUE(revised.ok() && revised_keys.ok());
  EXPECT_TRUE(revised_keys->clamp_to_limits);
  EXPECT_TRUE(CheckJointLimits(*skeleton, *revised).ok());
  auto revised_bake = BakeKeyframeClip(*revised_keys, *skeleton);
  ASSERT_TRUE(revised_bake.ok());
  ExpectSameBits(revised->rotations, revised_bake->rotations, "revised rotations");

  // An unknown flag in the keys BLOB (bytes 12..15) is corruption, not silently another bake.
  library_.reset();
  {
    RawDb raw_db(path_);
    raw_db.Exec(
        "UPDATE clip_keys SET data = substr(data, 1, 12) || x'06000000' || "
        "substr(data, 17)");
  }
  auto reopened = Library::Open(path_);
  ASSERT_TRUE(reopened.ok());
  auto unknown = (*reopened)->GetKeyframeClip(*id);
  EXPECT_EQ(unknown.status().code(), StatusCode::kCorruption);
  EXPECT_NE(unknown.status().message().find("unknown flags 6"), std::string::npos)
      << unknown.status().message();
}

}  // namespace
}  // namespace motionkb
