// The SQLite library, against real files in a temporary folder. SQLite's C API is used
// directly to inspect and tamper with the files behind the Library's back.
#include "db/library.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/gtc/quaternion.hpp>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "motion/group_path.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using testing::ExpectSameBits;

// ---------------------------------------------------------------- helpers

const Status& StatusOf(const Status& status) { return status; }
template <class T>
const Status& StatusOf(const Result<T>& result) {
  return result.status();
}
// Works for a Status and for a Result<T>.
#define ASSERT_OK(expr)                                                          \
  do {                                                                           \
    const auto& assert_ok_value_ = (expr);                                       \
    ASSERT_TRUE(assert_ok_value_.ok()) << StatusOf(assert_ok_value_).ToString(); \
  } while (0)
#define EXPECT_OK(expr)                                                          \
  do {                                                                           \
    const auto& expect_ok_value_ = (expr);                                       \
    EXPECT_TRUE(expect_ok_value_.ok()) << StatusOf(expect_ok_value_).ToString(); \
  } while (0)
#define EXPECT_CODE(expr, expected_code)                          \
  do {                                                            \
    const auto& expect_code_value_ = (expr);                      \
    EXPECT_EQ(StatusOf(expect_code_value_).code(), expected_code) \
        << StatusOf(expect_code_value_).ToString();               \
  } while (0)

bool Contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

// A plain SQLite connection to a library file, for looking inside and for tampering.
class RawDb {
 public:
  explicit RawDb(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
        SQLITE_OK) {
      ADD_FAILURE() << "cannot open " << path << ": " << sqlite3_errmsg(db_);
    }
  }
  ~RawDb() { sqlite3_close_v2(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;

  void Exec(const std::string& sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      ADD_FAILURE() << sql << ": " << (error ? error : "?");
    }
    sqlite3_free(error);
  }
  // The first column of the first row as text ("<no row>" when there is none).
  std::string Text(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
      ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db_);
      return "<error>";
    }
    std::string out = "<no row>";
    if (sqlite3_step(stmt) == SQLITE_ROW) {
      const unsigned char* text = sqlite3_column_text(stmt, 0);
      out = text ? reinterpret_cast<const char*>(text) : "<null>";
    }
    sqlite3_finalize(stmt);
    return out;
  }
  int64_t Int(const std::string& sql) { return std::stoll(Text(sql)); }

 private:
  sqlite3* db_ = nullptr;
};

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// hips -> spine -> head, hips -> leg; limits on the head, end sites on head and leg.
Skeleton MakeSkeleton() {
  Skeleton s;
  s.name = "test-body";
  s.joints = {
      {"hips", -1, {0.0f, 0.9f, 0.0f}, std::nullopt},
      {"spine", 0, {0.0f, 0.2f, 0.01f}, std::nullopt},
      {"head",
       1,
       {0.0f, 0.35f, 0.0f},
       JointLimits{EulerOrder::kYXZ, {-1.0f, -0.5f, -0.25f}, {1.0f, 0.5f, 0.25f}}},
      {"leg", 0, {0.1f, -0.05f, 0.0f}, std::nullopt},
  };
  s.end_sites = {{2, {0.0f, 0.12f, 0.0f}}, {3, {0.0f, -0.8f, 0.05f}}};
  return s;
}

// A valid clip of MakeSkeleton(): every float different, rotations unit length.
Clip MakeClip(const std::string& name, const std::string& group, int64_t skeleton_id,
              int frames = 5, double fps = 30.0, bool translations = false) {
  Clip clip;
  clip.name = name;
  clip.group = group;
  clip.skeleton_id = skeleton_id;
  clip.joint_count = 4;
  clip.fps = fps;
  const Skeleton s = MakeSkeleton();
  for (int f = 0; f < frames; ++f) {
    clip.root_positions.push_back({0.013f * f, 0.9f + 0.001f * f, -0.7f * f});
    for (int j = 0; j < 4; ++j) {
      const glm::vec3 axis = glm::normalize(glm::vec3(1.0f + j, 0.5f * f - 1.0f, 0.3f));
      clip.rotations.push_back(glm::angleAxis(0.05f * (f + 1) * (j + 1), axis));
      if (translations) {
        clip.translations.push_back(j == 0 ? glm::vec3(0.0f)
                                           : s.joints[j].offset + glm::vec3(0.001f * f, 0, 0));
      }
    }
  }
  clip.tags = {{"gait", "walk"}, {"speed", "1.2"}};
  clip.description = "a test clip called " + name;
  clip.source_file = name + ".bvh";
  clip.content_hash = "xxh3-128:00112233445566778899aabbccddeeff";
  return clip;
}

// Everything ReadClip returns must equal what PutClip was given.
void ExpectSameClip(const Clip& got, const Clip& put) {
  EXPECT_EQ(got.name, put.name);
  EXPECT_EQ(got.group, put.group);
  EXPECT_EQ(got.skeleton_id, put.skeleton_id);
  EXPECT_EQ(got.joint_count, put.joint_count);
  EXPECT_EQ(got.fps, put.fps);
  EXPECT_EQ(got.tags, put.tags);
  EXPECT_EQ(got.description, put.description);
  EXPECT_EQ(got.source_file, put.source_file);
  EXPECT_EQ(got.content_hash, put.content_hash);
  ExpectSameBits(got.root_positions, put.root_positions, put.name + " root positions");
  ExpectSameBits(got.rotations, put.rotations, put.name + " rotations");
  ExpectSameBits(got.translations, put.translations, put.name + " translations");
}

std::vector<std::string> Names(const std::vector<ClipInfo>& clips) {
  std::vector<std::string> names;
  for (const ClipInfo& c : clips) names.push_back(c.name);
  return names;
}

std::vector<std::string> ChildNames(const GroupNode& node) {
  std::vector<std::string> names;
  for (const GroupNode& c : node.children) names.push_back(c.name);
  return names;
}

class LibraryTest : public ::testing::Test {
 protected:
  void SetUp() override { Reopen(); }

  void Reopen(const OpenOptions& options = {}) {
    library_.reset();  // close first, so that the new connection sees the file as others would
    auto opened = Library::Open(path_, options);
    ASSERT_TRUE(opened.ok()) << opened.status().ToString();
    library_ = std::move(opened).value();
  }
  void Close() { library_.reset(); }

  // Stores MakeSkeleton() and returns its id.
  int64_t PutSkeleton() {
    auto id = library_->PutSkeleton(MakeSkeleton());
    EXPECT_TRUE(id.ok()) << id.status().ToString();
    return id.ok() ? *id : 0;
  }
  // Stores `clip` and returns its id (0 on failure, which also fails the test).
  int64_t Put(const Clip& clip) {
    auto id = library_->PutClip(clip);
    EXPECT_TRUE(id.ok()) << clip.name << ": " << id.status().ToString();
    return id.ok() ? *id : 0;
  }
  std::vector<std::string> AllClipNames() {
    auto clips = library_->ListClips("");
    EXPECT_TRUE(clips.ok()) << clips.status().ToString();
    return clips.ok() ? Names(*clips) : std::vector<std::string>{"<error>"};
  }

  testing::TempDir dir_;
  std::string path_ = dir_.File("library.mkb");
  std::unique_ptr<Library> library_;
};

// ---------------------------------------------------------------- open, reopen, format

TEST(LibraryOpenTest, OpenCreatesTheFileInWalModeAtTheCurrentSchemaVersion) {
  testing::TempDir dir;
  const std::string path = dir.File("new.mkb");
  ASSERT_FALSE(fs::exists(path));
  {
    auto library = Library::Open(path);
    ASSERT_OK(library);
    EXPECT_TRUE(fs::exists(path));
    EXPECT_EQ((*library)->schema_version(), Library::kSchemaVersion);
    EXPECT_EQ((*library)->path(), path);
  }
  RawDb raw(path);
  EXPECT_EQ(raw.Text("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(raw.Int("SELECT version FROM schema_version"), Library::kSchemaVersion);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM schema_version"), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM groups WHERE path = ''"), 1);
}

TEST_F(LibraryTest, ReopeningShowsEverythingCommitted) {
  const int64_t sid = PutSkeleton();
  const Clip walk = MakeClip("walk-1", "loco/walk", sid, 7, 30.0);
  const Clip run = MakeClip("run-1", "loco/run", sid, 3, 60.0, /*translations=*/true);
  Clip idle = MakeClip("idle", "", sid, 1, 24.0);
  idle.tags = {{"favourite", ""}, {"pose", "a-pose"}};
  const int64_t walk_id = Put(walk);
  const int64_t run_id = Put(run);
  const int64_t idle_id = Put(idle);
  ASSERT_OK(library_->CreateGroup("empty/leaf"));

  Reopen();
  auto skeletons = library_->ListSkeletons();
  ASSERT_OK(skeletons);
  ASSERT_EQ(skeletons->size(), 1u);
  EXPECT_EQ((*skeletons)[0].id, sid);
  EXPECT_EQ((*skeletons)[0].name, "test-body");
  EXPECT_EQ((*skeletons)[0].joint_count, 4);
  EXPECT_EQ((*skeletons)[0].unit_scale, 1.0f);
  EXPECT_EQ((*skeletons)[0].clip_count, 3);

  auto skeleton = library_->GetSkeleton(sid);
  ASSERT_OK(skeleton);
  const Skeleton expected = MakeSkeleton();
  EXPECT_EQ(skeleton->id, sid);
  ASSERT_EQ(skeleton->joint_count(), expected.joint_count());
  for (int j = 0; j < expected.joint_count(); ++j) {
    EXPECT_EQ(skeleton->joints[j].name, expected.joints[j].name);
    EXPECT_EQ(skeleton->joints[j].parent, expected.joints[j].parent);
    EXPECT_EQ(skeleton->joints[j].offset, expected.joints[j].offset) << j;  // exact
    EXPECT_EQ(skeleton->joints[j].limits.has_value(), expected.joints[j].limits.has_value());
  }
  ASSERT_TRUE(skeleton->joints[2].limits.has_value());
  EXPECT_EQ(skeleton->joints[2].limits->order, EulerOrder::kYXZ);
  EXPECT_EQ(skeleton->joints[2].limits->min, glm::vec3(-1.0f, -0.5f, -0.25f));
  EXPECT_EQ(skeleton->joints[2].limits->max, glm::vec3(1.0f, 0.5f, 0.25f));
  ASSERT_EQ(skeleton->end_sites.size(), 2u);
  EXPECT_EQ(skeleton->end_sites[1].parent, 3);
  EXPECT_EQ(skeleton->end_sites[1].offset, glm::vec3(0.0f, -0.8f, 0.05f));

  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"idle", "run-1", "walk-1"}));
  const std::vector<std::pair<int64_t, const Clip*>> stored = {
      {walk_id, &walk}, {run_id, &run}, {idle_id, &idle}};
  for (const auto& [id, put] : stored) {
    auto clip = library_->ReadClip(id);
    ASSERT_OK(clip);
    EXPECT_EQ(clip->id, id);
    ExpectSameClip(*clip, *put);
    auto info = library_->GetClipInfo(id);
    ASSERT_OK(info);
    EXPECT_EQ(info->frame_count, put->frame_count());
    EXPECT_EQ(info->has_translations, put->has_translations());
    EXPECT_EQ(info->frames_bytes, static_cast<int64_t>(24 + 4 * (3 * put->frame_count() +
                                                                 (put->has_translations() ? 7 : 4) *
                                                                     4 * put->frame_count())));
  }
  EXPECT_OK(library_->GroupTree("empty/leaf"));
  EXPECT_OK(library_->GroupTree("loco/walk"));
}

TEST_F(LibraryTest, ReadClipIsBitExactForAwkwardFloats) {
  const int64_t sid = PutSkeleton();
  Clip clip = MakeClip("awkward", "", sid, 3, 29.97, /*translations=*/true);
  clip.root_positions[0] = {-0.0f, std::numeric_limits<float>::denorm_min(), 1e-39f};
  clip.rotations[1] = glm::quat(-1.0f, -0.0f, 0.0f, -0.0f);  // w = -1: the same rotation as 1
  clip.translations[5] = {-0.0f, -std::numeric_limits<float>::denorm_min(), 123456.7f};
  const int64_t id = Put(clip);
  Reopen();
  auto back = library_->ReadClip(id);
  ASSERT_OK(back);
  ExpectSameClip(*back, clip);
  EXPECT_TRUE(std::signbit(back->root_positions[0].x));
}

TEST_F(LibraryTest, SchemaVersionMatchesTheBuild) {
  EXPECT_EQ(library_->schema_version(), Library::kSchemaVersion);
  Close();
  RawDb raw(path_);
  EXPECT_EQ(raw.Int("SELECT version FROM schema_version"), Library::kSchemaVersion);
}

TEST_F(LibraryTest, AnotherConnectionSeesOnlyCommittedWrites) {
  const int64_t sid = PutSkeleton();
  auto other = Library::Open(path_);
  ASSERT_OK(other);
  Put(MakeClip("first", "", sid));
  auto seen = (*other)->ListClips("");
  ASSERT_OK(seen);
  EXPECT_EQ(Names(*seen), (std::vector<std::string>{"first"}));

  auto txn = library_->BeginTransaction();
  ASSERT_OK(txn);
  Put(MakeClip("second", "", sid));
  seen = (*other)->ListClips("");
  ASSERT_OK(seen);
  EXPECT_EQ(Names(*seen), (std::vector<std::string>{"first"})) << "an open transaction leaked";
  ASSERT_OK(txn->Commit());
  seen = (*other)->ListClips("");
  ASSERT_OK(seen);
  EXPECT_EQ(Names(*seen), (std::vector<std::string>{"first", "second"}));
}

// What the service watches to see other processes' writes (api/service/server.cpp, Index()).
TEST_F(LibraryTest, DataVersionMovesForOtherConnectionsCommitsOnly) {
  const int64_t sid = PutSkeleton();
  OpenOptions read_only;
  read_only.read_only = true;
  auto watcher = Library::Open(path_, read_only);
  ASSERT_OK(watcher);
  auto before = (*watcher)->DataVersion();
  ASSERT_OK(before);
  EXPECT_EQ(*(*watcher)->DataVersion(), *before) << "nothing was committed";

  auto own = library_->DataVersion();
  ASSERT_OK(own);
  Put(MakeClip("first", "", sid));
  EXPECT_EQ(*library_->DataVersion(), *own) << "a connection's own commit does not count";
  const int64_t after_put = *(*watcher)->DataVersion();
  EXPECT_NE(after_put, *before);

  // Uncommitted writes do not move it; the commit does.
  auto txn = library_->BeginTransaction();
  ASSERT_OK(txn);
  Put(MakeClip("second", "", sid));
  EXPECT_EQ(*(*watcher)->DataVersion(), after_put) << "an open transaction leaked";
  ASSERT_OK(txn->Commit());
  EXPECT_NE(*(*watcher)->DataVersion(), after_put);
}

// ---------------------------------------------------------------- skeletons

TEST_F(LibraryTest, SkeletonsWithinToleranceShareARecord) {
  const int64_t id = PutSkeleton();
  ASSERT_GT(id, 0);
  EXPECT_EQ(library_->PutSkeleton(MakeSkeleton()).value(), id);

  Skeleton nudged = MakeSkeleton();
  nudged.joints[1].offset.x += 4e-6f;  // 4 micrometres, under the 10 micrometre tolerance
  nudged.end_sites[0].offset.y -= 4e-6f;
  EXPECT_EQ(library_->PutSkeleton(nudged).value(), id);

  Skeleton relabelled = MakeSkeleton();
  relabelled.name = "from another file";  // the label is not part of the structure
  EXPECT_EQ(library_->PutSkeleton(relabelled).value(), id);

  auto all = library_->ListSkeletons();
  ASSERT_OK(all);
  ASSERT_EQ(all->size(), 1u);
  EXPECT_EQ((*all)[0].name, "test-body") << "the first label stays";
}

TEST_F(LibraryTest, DifferentSkeletonsGetNewRecords) {
  const int64_t base = PutSkeleton();
  std::vector<int64_t> ids = {base};
  auto put_new = [&](const Skeleton& s, const std::string& what) {
    auto id = library_->PutSkeleton(s);
    ASSERT_TRUE(id.ok()) << what << ": " << id.status().ToString();
    for (int64_t seen : ids) EXPECT_NE(*id, seen) << what << " should get a new record";
    ids.push_back(*id);
  };

  Skeleton millimetre = MakeSkeleton();
  millimetre.joints[2].offset.y += 0.001f;
  put_new(millimetre, "a 1 mm offset difference");

  Skeleton thirty_microns = MakeSkeleton();
  thirty_microns.joints[3].offset.z += 3e-5f;
  put_new(thirty_microns, "a 30 micrometre offset difference");

  Skeleton site_moved = MakeSkeleton();
  site_moved.end_sites[1].offset.z += 0.001f;
  put_new(site_moved, "a 1 mm end-site difference");

  Skeleton renamed = MakeSkeleton();
  renamed.joints[3].name = "left_leg";
  put_new(renamed, "a different joint name");

  Skeleton reparented = MakeSkeleton();
  reparented.joints[3].parent = 1;
  put_new(reparented, "a different parent");

  Skeleton centimetres = MakeSkeleton();
  centimetres.unit_scale = 0.01f;
  put_new(centimetres, "a different unit scale");

  auto all = library_->ListSkeletons();
  ASSERT_OK(all);
  EXPECT_EQ(all->size(), ids.size());

  // Putting each again finds its own record, even among several with the same joint names.
  EXPECT_EQ(library_->PutSkeleton(millimetre).value(), ids[1]);
  EXPECT_EQ(library_->PutSkeleton(thirty_microns).value(), ids[2]);
  EXPECT_EQ(library_->PutSkeleton(centimetres).value(), ids[6]);
  EXPECT_EQ(library_->PutSkeleton(MakeSkeleton()).value(), base);
}

TEST_F(LibraryTest, InvalidSkeletonIsRefused) {
  Skeleton bad = MakeSkeleton();
  bad.joints[2].name = "spine";
  EXPECT_CODE(library_->PutSkeleton(bad), StatusCode::kInvalidArgument);
  auto all = library_->ListSkeletons();
  ASSERT_OK(all);
  EXPECT_TRUE(all->empty());
  EXPECT_CODE(library_->GetSkeleton(12345), StatusCode::kNotFound);
}

// ---------------------------------------------------------------- clips and groups

TEST_F(LibraryTest, PutClipCreatesTheGroupAndItsAncestors) {
  const int64_t sid = PutSkeleton();
  Put(MakeClip("back-1", "/locomotion/walk/back/", sid));
  auto tree = library_->GroupTree("");
  ASSERT_OK(tree);
  ASSERT_EQ(ChildNames(*tree), (std::vector<std::string>{"locomotion"}));
  const GroupNode& loco = tree->children[0];
  EXPECT_EQ(loco.path, "locomotion");
  ASSERT_EQ(ChildNames(loco), (std::vector<std::string>{"walk"}));
  EXPECT_EQ(loco.children[0].path, "locomotion/walk");
  ASSERT_EQ(ChildNames(loco.children[0]), (std::vector<std::string>{"back"}));
  EXPECT_EQ(loco.children[0].children[0].path, "locomotion/walk/back");

  auto info = library_->FindClip("back-1");
  ASSERT_OK(info);
  EXPECT_EQ(info->group, "locomotion/walk/back");  // normalized

  Close();
  RawDb raw(path_);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM groups"), 4);
  // Each group's parent_id points at the group one segment up.
  EXPECT_EQ(raw.Int("SELECT count(*) FROM groups g JOIN groups p ON p.id = g.parent_id WHERE "
                    "(g.path = 'locomotion' AND p.path = '') OR "
                    "(g.path = 'locomotion/walk' AND p.path = 'locomotion') OR "
                    "(g.path = 'locomotion/walk/back' AND p.path = 'locomotion/walk')"),
            3);
}

// A library with clips spread over a small tree (totals worked out in GroupTreeTotals).
class GroupedLibraryTest : public LibraryTest {
 protected:
  void SetUp() override {
    LibraryTest::SetUp();
    sid_ = PutSkeleton();
    // Inserted out of name order on purpose.
    Put(MakeClip("walker-1", "loco/walker", sid_, 4, 4.0));    // 0.75 s
    Put(MakeClip("walk-2", "loco/walk", sid_, 7, 60.0));       // 0.1 s
    Put(MakeClip("walk-1", "loco/walk", sid_, 10, 30.0));      // 0.3 s
    Put(MakeClip("back-1", "loco/walk/back", sid_, 5, 10.0));  // 0.4 s
    Put(MakeClip("run-1", "loco/run", sid_, 3, 20.0));         // 0.1 s
    Put(MakeClip("jump", "acrobat", sid_, 21, 50.0));          // 0.4 s
    Put(MakeClip("idle", "", sid_, 2, 1.0));                   // 1.0 s
  }
  int64_t sid_ = 0;
};

void ExpectTotals(const GroupNode& node, const std::string& path, int64_t own_clips, int64_t clips,
                  int64_t frames, double seconds) {
  EXPECT_EQ(node.path, path);
  EXPECT_EQ(node.own_clips, own_clips) << path;
  EXPECT_EQ(node.clips, clips) << path;
  EXPECT_EQ(node.frames, frames) << path;
  EXPECT_NEAR(node.seconds, seconds, 1e-9) << path;
}

TEST_F(GroupedLibraryTest, GroupTreeTotals) {
  auto tree = library_->GroupTree("");
  ASSERT_OK(tree);
  // frames: 4 + 7 + 10 + 5 + 3 + 21 + 2 = 52; seconds: 0.75 + 0.1 + 0.3 + 0.4 + 0.1 + 0.4 + 1.
  ExpectTotals(*tree, "", 1, 7, 52, 3.05);
  EXPECT_EQ(tree->name, "");
  ASSERT_EQ(ChildNames(*tree), (std::vector<std::string>{"acrobat", "loco"}));
  ExpectTotals(tree->children[0], "acrobat", 1, 1, 21, 0.4);
  const GroupNode& loco = tree->children[1];
  ExpectTotals(loco, "loco", 0, 5, 29, 1.65);
  ASSERT_EQ(ChildNames(loco), (std::vector<std::string>{"run", "walk", "walker"}));
  ExpectTotals(loco.children[0], "loco/run", 1, 1, 3, 0.1);
  ExpectTotals(loco.children[1], "loco/walk", 2, 3, 22, 0.8);
  ExpectTotals(loco.children[2], "loco/walker", 1, 1, 4, 0.75);
  ASSERT_EQ(ChildNames(loco.children[1]), (std::vector<std::string>{"back"}));
  ExpectTotals(loco.children[1].children[0], "loco/walk/back", 1, 1, 5, 0.4);
}

TEST_F(GroupedLibraryTest, GroupTreeOfASubtree) {
  auto walk = library_->GroupTree("/loco/walk/");
  ASSERT_OK(walk);
  ExpectTotals(*walk, "loco/walk", 2, 3, 22, 0.8);
  EXPECT_EQ(walk->name, "walk");
  EXPECT_EQ(ChildNames(*walk), (std::vector<std::string>{"back"}));

  auto leaf = library_->GroupTree("loco/walk/back");
  ASSERT_OK(leaf);
  ExpectTotals(*leaf, "loco/walk/back", 1, 1, 5, 0.4);
  EXPECT_TRUE(leaf->children.empty());

  EXPECT_CODE(library_->GroupTree("loco/wal"), StatusCode::kNotFound);
  EXPECT_CODE(library_->GroupTree("nowhere"), StatusCode::kNotFound);
  EXPECT_CODE(library_->GroupTree("a//b"), StatusCode::kInvalidArgument);
}

TEST_F(GroupedLibraryTest, ListClipsIncludesDescendantsButNotSiblingsWithTheSamePrefix) {
  auto walk = library_->ListClips("loco/walk");
  ASSERT_OK(walk);
  // Ordered by group, then name.
  EXPECT_EQ(Names(*walk), (std::vector<std::string>{"walk-1", "walk-2", "back-1"}));
  auto loco = library_->ListClips("loco");
  ASSERT_OK(loco);
  EXPECT_EQ(Names(*loco),
            (std::vector<std::string>{"run-1", "walk-1", "walk-2", "back-1", "walker-1"}));
  auto walker = library_->ListClips("loco/walker");
  ASSERT_OK(walker);
  EXPECT_EQ(Names(*walker), (std::vector<std::string>{"walker-1"}));
  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"idle", "jump", "run-1", "walk-1", "walk-2",
                                                      "back-1", "walker-1"}));
  auto none = library_->ListClips("lo");
  ASSERT_OK(none);
  EXPECT_TRUE(none->empty());
  EXPECT_CODE(library_->ListClips("loco//walk"), StatusCode::kInvalidArgument);

  // Listed clips carry their metadata and tags.
  for (const ClipInfo& info : *walk) {
    EXPECT_EQ(info.tags, (std::map<std::string, std::string>{{"gait", "walk"}, {"speed", "1.2"}}));
    EXPECT_EQ(info.skeleton_id, sid_);
    EXPECT_EQ(info.source_file, info.name + ".bvh");
  }
  EXPECT_EQ((*walk)[0].frame_count, 10);
  EXPECT_EQ((*walk)[0].fps, 30.0);
  EXPECT_NEAR((*walk)[0].duration_seconds(), 0.3, 1e-12);
}

TEST_F(LibraryTest, DuplicateNameIsRefusedAndChangesNothing) {
  const int64_t sid = PutSkeleton();
  const Clip original = MakeClip("walk", "old", sid, 5);
  const int64_t id = Put(original);

  Clip other = MakeClip("walk", "other/place", sid, 3, 60.0, /*translations=*/true);
  other.tags = {{"new", "tag"}};
  EXPECT_CODE(library_->PutClip(other), StatusCode::kAlreadyExists);

  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"walk"}));
  auto back = library_->ReadClip(id);
  ASSERT_OK(back);
  ExpectSameClip(*back, original);
  EXPECT_CODE(library_->GroupTree("other"), StatusCode::kNotFound);
  Close();
  RawDb raw(path_);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_frames"), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_tags"), 2);
}

TEST_F(LibraryTest, ReplaceReplacesFramesTagsAndGroup) {
  const int64_t sid = PutSkeleton();
  Put(MakeClip("walk", "old", sid, 5));
  Clip replacement = MakeClip("walk", "new/place", sid, 3, 60.0, /*translations=*/true);
  replacement.tags = {{"take", "2"}};
  replacement.root_positions[0].x = 42.0f;
  auto id = library_->PutClip(replacement, {.replace = true});
  ASSERT_OK(id);

  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"walk"}));
  auto found = library_->FindClip("walk");
  ASSERT_OK(found);
  EXPECT_EQ(found->id, *id);
  auto back = library_->ReadClip(*id);
  ASSERT_OK(back);
  ExpectSameClip(*back, replacement);
  Close();
  RawDb raw(path_);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clips"), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_frames"), 1);
  EXPECT_EQ(raw.Text("SELECT group_concat(key || '=' || value) FROM clip_tags"), "take=2");
}

TEST_F(LibraryTest, InvalidClipsAreRefusedAndStoreNothing) {
  const int64_t sid = PutSkeleton();
  struct Case {
    std::string what;
    std::function<void(Clip&)> spoil;
    StatusCode code = StatusCode::kInvalidArgument;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Case> cases = {
      {"NaN rotation", [&](Clip& c) { c.rotations[6].y = nan; }},
      {"non-unit rotation", [](Clip& c) { c.rotations[2] = glm::quat(2, 0, 0, 0); }},
      {"NaN root position", [&](Clip& c) { c.root_positions[1].z = nan; }},
      {"infinite translation",
       [](Clip& c) {
         c.translations.assign(c.rotations.size(), glm::vec3(0.0f));
         c.translations[5].x = std::numeric_limits<float>::infinity();
       }},
      {"one rotation short", [](Clip& c) { c.rotations.pop_back(); }},
      {"one root position too many",
       [](Clip& c) {
         c.root_positions.push_back({0, 0, 0});
       }},
      {"translations of the wrong size", [](Clip& c) { c.translations.assign(3, glm::vec3(0)); }},
      {"joint count not the skeleton's", [](Clip& c) { c.joint_count = 3; }},
      {"no frames",
       [](Clip& c) {
         c.root_positions.clear();
         c.rotations.clear();
       }},
      {"zero fps", [](Clip& c) { c.fps = 0.0; }},
      {"NaN fps", [](Clip& c) { c.fps = std::nan(""); }},
      {"tag key a=b", [](Clip& c) { c.tags["a=b"] = "1"; }},
      {"empty tag key", [](Clip& c) { c.tags[""] = "1"; }},
      {"tag key with a space", [](Clip& c) { c.tags["a b"] = "1"; }},
      {"tag value with a newline", [](Clip& c) { c.tags["note"] = "line\nbreak"; }},
      {"name starting with #", [](Clip& c) { c.name = "#7"; }},
      {"empty name", [](Clip& c) { c.name = ""; }},
      {"name with a control character", [](Clip& c) { c.name = "walk\t1"; }},
      {"bad group path", [](Clip& c) { c.group = "g//h"; }},
      {"group path with ..", [](Clip& c) { c.group = "g/../h"; }},
      {"unknown skeleton", [](Clip& c) { c.skeleton_id = 9999; }, StatusCode::kNotFound},
  };
  for (const Case& test : cases) {
    Clip clip = MakeClip("spoilt", "g/h", sid);
    test.spoil(clip);
    EXPECT_CODE(library_->PutClip(clip), test.code);
    EXPECT_TRUE(AllClipNames().empty()) << test.what << " stored a clip";
    EXPECT_CODE(library_->GroupTree("g"), StatusCode::kNotFound);
  }
  Close();
  RawDb raw(path_);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clips"), 0);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_frames"), 0);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_tags"), 0);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM groups"), 1);
}

// ---------------------------------------------------------------- transactions

TEST_F(LibraryTest, TransactionRolledBackOnDestructionStoresNothing) {
  {
    auto txn = library_->BeginTransaction();
    ASSERT_OK(txn);
    const int64_t sid = PutSkeleton();
    Put(MakeClip("a", "g", sid));
    Put(MakeClip("b", "g/h", sid));
    EXPECT_EQ(AllClipNames().size(), 2u) << "visible inside the transaction";
  }
  EXPECT_TRUE(AllClipNames().empty());
  Reopen();
  EXPECT_TRUE(AllClipNames().empty());
  auto skeletons = library_->ListSkeletons();
  ASSERT_OK(skeletons);
  EXPECT_TRUE(skeletons->empty());
  EXPECT_CODE(library_->GroupTree("g"), StatusCode::kNotFound);
}

TEST_F(LibraryTest, CommittedTransactionKeepsEverything) {
  {
    auto txn = library_->BeginTransaction();
    ASSERT_OK(txn);
    const int64_t sid = PutSkeleton();
    Put(MakeClip("a", "g", sid));
    ASSERT_OK(txn->Commit());
    EXPECT_CODE(txn->Commit(), StatusCode::kFailedPrecondition);
  }
  Reopen();
  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"a"}));
}

TEST_F(LibraryTest, TransactionsDoNotNest) {
  auto outer = library_->BeginTransaction();
  ASSERT_OK(outer);
  EXPECT_FALSE(library_->BeginTransaction().ok());
  const int64_t sid = PutSkeleton();
  Put(MakeClip("a", "", sid));
  ASSERT_OK(outer->Commit());
  Reopen();
  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"a"}));
}

TEST_F(LibraryTest, SavepointWithoutReleaseUndoesOnlyItsWrites) {
  {
    auto txn = library_->BeginTransaction();
    ASSERT_OK(txn);
    const int64_t sid = PutSkeleton();
    Put(MakeClip("before", "kept", sid));
    {
      auto savepoint = library_->BeginSavepoint();
      ASSERT_OK(savepoint);
      Put(MakeClip("undone", "savepoint/only", sid));
      ASSERT_OK(library_->UpdateTags(library_->FindClip("before")->id, {{"gait", "run"}}, {}));
    }
    {
      auto savepoint = library_->BeginSavepoint();
      ASSERT_OK(savepoint);
      Put(MakeClip("released", "kept", sid));
      ASSERT_OK(savepoint->Release());
    }
    Put(MakeClip("after", "kept", sid));
    ASSERT_OK(txn->Commit());
  }
  Reopen();
  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"after", "before", "released"}));
  EXPECT_CODE(library_->GroupTree("savepoint"), StatusCode::kNotFound);
  auto before = library_->FindClip("before");
  ASSERT_OK(before);
  EXPECT_EQ(before->tags.at("gait"), "walk") << "the tag change inside the savepoint stayed";
}

// ---------------------------------------------------------------- find, move, rename, remove

TEST_F(LibraryTest, FindClipByNameHashIdAndBareNumber) {
  const int64_t sid = PutSkeleton();
  const int64_t alpha = Put(MakeClip("alpha", "", sid));
  const int64_t beta = Put(MakeClip("beta", "", sid));
  // A clip whose name is alpha's id written as a number.
  const int64_t numeric = Put(MakeClip(std::to_string(alpha), "", sid));
  ASSERT_NE(numeric, alpha);

  EXPECT_EQ(library_->FindClip("alpha").value().id, alpha);
  EXPECT_EQ(library_->FindClip("#" + std::to_string(beta)).value().id, beta);
  EXPECT_EQ(library_->FindClip(std::to_string(beta)).value().id, beta) << "bare number";
  // A name wins over an id; "#" always means an id.
  EXPECT_EQ(library_->FindClip(std::to_string(alpha)).value().id, numeric);
  EXPECT_EQ(library_->FindClip("#" + std::to_string(alpha)).value().id, alpha);
  EXPECT_EQ(library_->FindClip("#" + std::to_string(numeric)).value().name, std::to_string(alpha));

  EXPECT_CODE(library_->FindClip("gamma"), StatusCode::kNotFound);
  EXPECT_CODE(library_->FindClip("#9999"), StatusCode::kNotFound);
  EXPECT_CODE(library_->FindClip("9999"), StatusCode::kNotFound);
  EXPECT_CODE(library_->FindClip("#"), StatusCode::kNotFound);
  EXPECT_CODE(library_->FindClip("#-1"), StatusCode::kNotFound);
  EXPECT_CODE(library_->FindClip("#0"), StatusCode::kNotFound);
  EXPECT_CODE(library_->FindClip("#2x"), StatusCode::kNotFound);
  EXPECT_CODE(library_->FindClip(""), StatusCode::kInvalidArgument);
  EXPECT_CODE(library_->GetClipInfo(9999), StatusCode::kNotFound);
  EXPECT_CODE(library_->ReadClip(9999), StatusCode::kNotFound);
}

TEST_F(LibraryTest, MoveClip) {
  const int64_t sid = PutSkeleton();
  const int64_t id = Put(MakeClip("walk", "old", sid, 4));
  ASSERT_OK(library_->MoveClip(id, "/new/place/"));
  EXPECT_EQ(library_->GetClipInfo(id).value().group, "new/place");
  auto tree = library_->GroupTree("");
  ASSERT_OK(tree);
  ASSERT_EQ(ChildNames(*tree), (std::vector<std::string>{"new", "old"}));
  ExpectTotals(tree->children[0], "new", 0, 1, 4, 0.1);
  ExpectTotals(tree->children[1], "old", 0, 0, 0, 0.0);  // the old group stays, empty

  ASSERT_OK(library_->MoveClip(id, ""));
  EXPECT_EQ(library_->GetClipInfo(id).value().group, "");
  EXPECT_CODE(library_->MoveClip(id, "a//b"), StatusCode::kInvalidArgument);
  EXPECT_CODE(library_->MoveClip(9999, "x"), StatusCode::kNotFound);
  EXPECT_CODE(library_->GroupTree("x"), StatusCode::kNotFound);
  EXPECT_EQ(library_->GetClipInfo(id).value().group, "");
}

TEST_F(LibraryTest, RenameClip) {
  const int64_t sid = PutSkeleton();
  const int64_t one = Put(MakeClip("one", "", sid));
  const int64_t two = Put(MakeClip("two", "", sid));
  ASSERT_OK(library_->RenameClip(one, "uno"));
  EXPECT_CODE(library_->FindClip("one"), StatusCode::kNotFound);
  EXPECT_EQ(library_->FindClip("uno").value().id, one);

  EXPECT_CODE(library_->RenameClip(one, "two"), StatusCode::kAlreadyExists);
  EXPECT_EQ(library_->GetClipInfo(one).value().name, "uno");
  EXPECT_EQ(library_->GetClipInfo(two).value().name, "two");
  EXPECT_OK(library_->RenameClip(one, "uno"));  // to its own name
  EXPECT_CODE(library_->RenameClip(one, "#3"), StatusCode::kInvalidArgument);
  EXPECT_CODE(library_->RenameClip(one, ""), StatusCode::kInvalidArgument);
  EXPECT_CODE(library_->RenameClip(9999, "nine"), StatusCode::kNotFound);
  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"two", "uno"}));
}

TEST_F(LibraryTest, RemoveClipTakesItsFramesAndTags) {
  const int64_t sid = PutSkeleton();
  const int64_t gone = Put(MakeClip("gone", "g", sid));
  const int64_t kept = Put(MakeClip("kept", "g", sid));
  ASSERT_OK(library_->RemoveClip(gone));
  EXPECT_CODE(library_->GetClipInfo(gone), StatusCode::kNotFound);
  EXPECT_CODE(library_->ReadClip(gone), StatusCode::kNotFound);
  EXPECT_CODE(library_->RemoveClip(gone), StatusCode::kNotFound);
  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"kept"}));
  EXPECT_OK(library_->ReadClip(kept));

  Close();
  RawDb raw(path_);
  const std::string g = std::to_string(gone), k = std::to_string(kept);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clips WHERE id = " + g), 0);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_frames WHERE clip_id = " + g), 0);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_tags WHERE clip_id = " + g), 0);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_frames WHERE clip_id = " + k), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM clip_tags WHERE clip_id = " + k), 2);
}

TEST_F(LibraryTest, UpdateTagsSetsThenRemoves) {
  const int64_t sid = PutSkeleton();
  Clip clip = MakeClip("c", "", sid);
  clip.tags = {{"gait", "run"}, {"old", "x"}, {"keep", "1"}};
  const int64_t id = Put(clip);
  using Tags = std::map<std::string, std::string>;

  ASSERT_OK(library_->UpdateTags(id, {{"gait", "walk"}, {"speed", "fast"}, {"bare", ""}},
                                 {"old", "never-there"}));
  EXPECT_EQ(library_->GetClipInfo(id).value().tags,
            (Tags{{"bare", ""}, {"gait", "walk"}, {"keep", "1"}, {"speed", "fast"}}));

  // Set and remove the same key: removal comes last.
  ASSERT_OK(library_->UpdateTags(id, {{"keep", "2"}}, {"keep"}));
  const Tags expected = {{"bare", ""}, {"gait", "walk"}, {"speed", "fast"}};
  EXPECT_EQ(library_->GetClipInfo(id).value().tags, expected);

  // A bad key refuses the whole update.
  EXPECT_CODE(library_->UpdateTags(id, {{"fine", "1"}, {"a=b", "2"}}, {"gait"}),
              StatusCode::kInvalidArgument);
  EXPECT_EQ(library_->GetClipInfo(id).value().tags, expected);
  EXPECT_CODE(library_->UpdateTags(9999, {{"x", "1"}}, {}), StatusCode::kNotFound);

  Reopen();
  EXPECT_EQ(library_->FindClip("c").value().tags, expected);
  EXPECT_EQ(library_->ReadClip(id).value().tags, expected);
}

TEST_F(LibraryTest, RemoveGroup) {
  const int64_t sid = PutSkeleton();
  ASSERT_OK(library_->CreateGroup("a/b/c"));
  ASSERT_OK(library_->CreateGroup("a/b/c"));  // exists: a no-op
  Put(MakeClip("clip", "a/x", sid));

  EXPECT_CODE(library_->RemoveGroup("a/x"), StatusCode::kFailedPrecondition);  // has a clip
  EXPECT_CODE(library_->RemoveGroup("a/b"), StatusCode::kFailedPrecondition);  // has a subgroup
  EXPECT_CODE(library_->RemoveGroup("a"), StatusCode::kFailedPrecondition);
  EXPECT_OK(library_->GroupTree("a/b/c"));

  ASSERT_OK(library_->RemoveGroup("/a/b/c/"));
  EXPECT_CODE(library_->GroupTree("a/b/c"), StatusCode::kNotFound);
  ASSERT_OK(library_->RemoveGroup("a/b"));
  EXPECT_CODE(library_->GroupTree("a/b"), StatusCode::kNotFound);
  EXPECT_CODE(library_->RemoveGroup("a/b"), StatusCode::kNotFound);

  EXPECT_CODE(library_->RemoveGroup(""), StatusCode::kInvalidArgument);
  EXPECT_CODE(library_->RemoveGroup("/"), StatusCode::kInvalidArgument);
  EXPECT_CODE(library_->RemoveGroup("a//x"), StatusCode::kInvalidArgument);
  EXPECT_OK(library_->GroupTree(""));
  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"clip"}));
}

// ---------------------------------------------------------------- opening bad files

TEST(LibraryOpenTest, RandomBytesAreNotALibrary) {
  testing::TempDir dir;
  std::mt19937 rng(17);
  std::string noise(8192, '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  const std::string path = dir.Write("noise.mkb", noise);

  auto library = Library::Open(path);
  ASSERT_FALSE(library.ok());
  EXPECT_TRUE(Contains(library.status().message(), "not a motionkb library"))
      << library.status().ToString();
  EXPECT_TRUE(Contains(library.status().message(), path)) << library.status().ToString();
  EXPECT_EQ(ReadBytes(path), noise) << "a failed open must not change the file";

  OpenOptions read_only;
  read_only.read_only = true;
  auto again = Library::Open(path, read_only);
  ASSERT_FALSE(again.ok());
  EXPECT_TRUE(Contains(again.status().message(), "not a motionkb library"))
      << again.status().ToString();
}

TEST(LibraryOpenTest, ShortTextFileIsNotALibrary) {
  testing::TempDir dir;
  const std::string path = dir.Write("notes.txt", "hello, this is not a database\n");
  auto library = Library::Open(path);
  ASSERT_FALSE(library.ok());
  EXPECT_TRUE(Contains(library.status().message(), "not a motionkb library"))
      << library.status().ToString();
}

TEST(LibraryOpenTest, SqliteFileWithOtherTablesIsNotALibrary) {
  testing::TempDir dir;
  const std::string path = dir.File("other.db");
  {
    RawDb raw(path);
    raw.Exec(
        "CREATE TABLE customers (id INTEGER PRIMARY KEY, name TEXT);"
        "INSERT INTO customers (name) VALUES ('ada');");
  }
  auto library = Library::Open(path);
  ASSERT_FALSE(library.ok());
  EXPECT_EQ(library.status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(library.status().message(), "not a motionkb library"))
      << library.status().ToString();

  RawDb raw(path);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_master WHERE name = 'schema_version'"), 0);
  EXPECT_EQ(raw.Text("SELECT name FROM customers"), "ada");
  EXPECT_EQ(raw.Text("PRAGMA journal_mode"), "delete")
      << "opening somebody else's database must not switch it to WAL";
}

TEST_F(LibraryTest, NewerSchemaVersionIsRefused) {
  Close();
  {
    RawDb raw(path_);
    raw.Exec("UPDATE schema_version SET version = " + std::to_string(Library::kSchemaVersion + 1));
  }
  for (bool read_only : {false, true}) {
    OpenOptions options;
    options.read_only = read_only;
    auto library = Library::Open(path_, options);
    ASSERT_FALSE(library.ok());
    EXPECT_EQ(library.status().code(), StatusCode::kFailedPrecondition);
    EXPECT_TRUE(Contains(library.status().message(), "newer motionkb"))
        << library.status().ToString();
  }
  RawDb raw(path_);
  EXPECT_EQ(raw.Int("SELECT version FROM schema_version"), Library::kSchemaVersion + 1);
}

// A second row could hide a newer version behind an older one; a negative or non-integer one
// would be read as some version and migrated over. Each is refused naming what is stored.
TEST_F(LibraryTest, MalformedSchemaVersionIsRefusedNamingTheValue) {
  Close();
  const std::string current = std::to_string(Library::kSchemaVersion);
  struct Case {
    std::string sql;       // what the file's schema_version is made to hold
    std::string expected;  // in the error
  };
  const std::vector<Case> cases = {
      {"INSERT INTO schema_version VALUES (" + std::to_string(Library::kSchemaVersion + 1) + ")",
       "schema_version has 2 rows (" + current + ", " +
           std::to_string(Library::kSchemaVersion + 1) + ")"},
      {"UPDATE schema_version SET version = -1", "schema_version is -1, not a schema version"},
      {"UPDATE schema_version SET version = 'three'",
       "schema_version is 'three', not a schema version"},
      {"UPDATE schema_version SET version = 2.5", "schema_version is 2.5, not a schema version"},
      {"DELETE FROM schema_version", "schema_version table is empty"},
  };
  const std::string pristine = path_ + ".pristine";
  fs::copy_file(path_, pristine);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.sql);
    fs::copy_file(pristine, path_, fs::copy_options::overwrite_existing);
    {
      RawDb raw(path_);
      raw.Exec(c.sql);
    }
    for (bool read_only : {false, true}) {
      OpenOptions options;
      options.read_only = read_only;
      auto library = Library::Open(path_, options);
      ASSERT_FALSE(library.ok());
      EXPECT_EQ(library.status().code(), StatusCode::kCorruption);
      EXPECT_TRUE(Contains(library.status().message(), c.expected)) << library.status().ToString();
    }
  }
}

TEST(LibraryOpenTest, MissingFileWithoutCreateIsNotFound) {
  testing::TempDir dir;
  const std::string path = dir.File("missing.mkb");
  OpenOptions options;
  options.create_if_missing = false;
  auto library = Library::Open(path, options);
  ASSERT_FALSE(library.ok());
  EXPECT_EQ(library.status().code(), StatusCode::kNotFound) << library.status().ToString();
  EXPECT_FALSE(fs::exists(path));

  options.read_only = true;
  library = Library::Open(path, options);
  ASSERT_FALSE(library.ok());
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(LibraryTest, ExistingFileOpensWithoutCreate) {
  OpenOptions options;
  options.create_if_missing = false;
  Reopen(options);
  EXPECT_EQ(library_->schema_version(), Library::kSchemaVersion);
}

TEST_F(LibraryTest, ReadOnlyRefusesWrites) {
  const int64_t sid = PutSkeleton();
  const int64_t id = Put(MakeClip("walk", "g", sid));
  OpenOptions options;
  options.read_only = true;
  Reopen(options);

  // Reads work.
  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"walk"}));
  EXPECT_OK(library_->ReadClip(id));
  EXPECT_OK(library_->GroupTree(""));

  // Writes do not.
  Skeleton other = MakeSkeleton();
  other.joints[3].name = "other_leg";
  EXPECT_FALSE(library_->PutSkeleton(other).ok());
  EXPECT_FALSE(library_->PutClip(MakeClip("run", "h", sid)).ok());
  EXPECT_FALSE(library_->RenameClip(id, "renamed").ok());
  EXPECT_FALSE(library_->MoveClip(id, "elsewhere").ok());
  EXPECT_FALSE(library_->UpdateTags(id, {{"x", "1"}}, {"gait"}).ok());
  EXPECT_FALSE(library_->CreateGroup("new").ok());
  EXPECT_FALSE(library_->RemoveClip(id).ok());
  EXPECT_FALSE(library_->RemoveGroup("g").ok());  // refused either way: g is not empty

  Reopen();
  EXPECT_EQ(AllClipNames(), (std::vector<std::string>{"walk"}));
  auto info = library_->GetClipInfo(id);
  ASSERT_OK(info);
  EXPECT_EQ(info->group, "g");
  EXPECT_EQ(info->tags, (std::map<std::string, std::string>{{"gait", "walk"}, {"speed", "1.2"}}));
  EXPECT_EQ(library_->ListSkeletons().value().size(), 1u);
  EXPECT_CODE(library_->GroupTree("new"), StatusCode::kNotFound);
}

// ---------------------------------------------------------------- check

class CheckTest : public GroupedLibraryTest {
 protected:
  // Runs Check() on a freshly opened library and returns its problems joined by newlines.
  std::string Problems(CheckReport* report_out = nullptr) {
    Reopen();
    auto report = library_->Check();
    EXPECT_TRUE(report.ok()) << report.status().ToString();
    if (!report.ok()) return "<check failed>";
    if (report_out) *report_out = *report;
    std::string text;
    for (const std::string& p : report->problems) text += p + "\n";
    return text;
  }
  // Runs `sql` against the closed library file.
  void Tamper(const std::string& sql) {
    Close();
    RawDb raw(path_);
    raw.Exec(sql);
  }
  int64_t IdOf(const std::string& name) { return library_->FindClip(name).value().id; }
};

TEST_F(CheckTest, GoodLibraryIsOk) {
  CheckReport report;
  EXPECT_EQ(Problems(&report), "");
  EXPECT_TRUE(report.ok());
  EXPECT_EQ(report.clips_checked, 7);
  EXPECT_EQ(report.skeletons_checked, 1);
}

TEST_F(CheckTest, DetectsATruncatedFramesBlob) {
  const int64_t id = IdOf("walk-2");
  Tamper("UPDATE clip_frames SET data = substr(data, 1, 100) WHERE clip_id = " +
         std::to_string(id));
  CheckReport report;
  const std::string problems = Problems(&report);
  EXPECT_FALSE(report.ok());
  EXPECT_EQ(report.problems.size(), 1u) << problems;
  EXPECT_TRUE(Contains(problems, "walk-2")) << problems;
  EXPECT_EQ(report.clips_checked, 7) << "checking goes on past a bad clip";

  auto clip = library_->ReadClip(id);
  EXPECT_CODE(clip, StatusCode::kCorruption);
  EXPECT_TRUE(Contains(clip.status().message(), "walk-2")) << clip.status().ToString();
  EXPECT_OK(library_->ReadClip(IdOf("walk-1")));
}

TEST_F(CheckTest, DetectsAMissingFramesRow) {
  const int64_t id = IdOf("jump");
  Tamper("DELETE FROM clip_frames WHERE clip_id = " + std::to_string(id));
  const std::string problems = Problems();
  EXPECT_TRUE(Contains(problems, "jump")) << problems;
  EXPECT_CODE(library_->ReadClip(id), StatusCode::kCorruption);
}

TEST_F(CheckTest, DetectsAFrameCountMismatch) {
  const int64_t id = IdOf("back-1");
  Tamper("UPDATE clips SET frame_count = frame_count + 1 WHERE id = " + std::to_string(id));
  CheckReport report;
  const std::string problems = Problems(&report);
  EXPECT_EQ(report.problems.size(), 1u) << problems;
  EXPECT_TRUE(Contains(problems, "back-1")) << problems;
  EXPECT_TRUE(Contains(problems, "5") && Contains(problems, "6"))
      << "the message should give both frame counts: " << problems;
  EXPECT_CODE(library_->ReadClip(id), StatusCode::kCorruption);
}

TEST_F(CheckTest, DetectsATranslationFlagMismatch) {
  const int64_t id = IdOf("run-1");
  Tamper("UPDATE clips SET has_translations = 1 WHERE id = " + std::to_string(id));
  const std::string problems = Problems();
  EXPECT_TRUE(Contains(problems, "run-1")) << problems;
  EXPECT_CODE(library_->ReadClip(id), StatusCode::kCorruption);
}

TEST_F(CheckTest, DetectsAJointCountMismatch) {
  const int64_t id = IdOf("idle");
  Tamper("UPDATE clips SET joint_count = 3 WHERE id = " + std::to_string(id));
  const std::string problems = Problems();
  EXPECT_TRUE(Contains(problems, "idle")) << problems;
  EXPECT_CODE(library_->ReadClip(id), StatusCode::kCorruption);
}

TEST_F(CheckTest, DetectsAGroupCutFromItsParent) {
  Tamper("UPDATE groups SET parent_id = NULL WHERE path = 'loco/walk'");
  const std::string problems = Problems();
  EXPECT_TRUE(Contains(problems, "loco/walk")) << problems;
}

TEST_F(CheckTest, DetectsAClipWhoseSkeletonIsGone) {
  // The raw connection does not enforce foreign keys, so this leaves clips dangling.
  Tamper("DELETE FROM joints; DELETE FROM end_sites; DELETE FROM skeletons;");
  CheckReport report;
  const std::string problems = Problems(&report);
  EXPECT_FALSE(report.ok());
  EXPECT_TRUE(Contains(problems, "foreign key")) << problems;
  EXPECT_TRUE(Contains(problems, "walk-1")) << problems;
}

}  // namespace
}  // namespace motionkb
