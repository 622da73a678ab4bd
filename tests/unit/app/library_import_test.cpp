// ImportMotionFiles into a real library file: per-file all-or-nothing, the report, re-imports,
// replacing, name patterns and group prefixes.

#include "app/library_import.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "db/library.h"
#include "tests/support/test_support.h"
#include "tests/support/three_joint_bvh.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

// A three-joint walk in centimetres: the root moves 1 cm along +X per frame. `extra_joint`
// adds a fourth joint, which makes a skeleton that cannot share a record with the others.
std::string WalkBvh(int frames, bool extra_joint = false) {
  return testing::ThreeJointBvh(
      frames,
      [](int f) { return std::to_string(f) + " 90 0 0 0 0 " + std::to_string(f) + " 0 0 0 0 0"; },
      extra_joint);
}

// 1-based line of the first `needle` in `text`, counted by hand.
int LineOf(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

// WalkBvh(4) with a word in place of the last value of its third frame: it fails there.
std::string BrokenBvh() {
  std::string text = WalkBvh(4);
  return text.replace(text.find("2 90 0 0 0 0 2 0 0 0 0 0"), 24, "2 90 0 0 0 0 2 0 0 0 0 oops");
}

class LibraryImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto library = Library::Open(temp_.File("lib.mkb"));
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    library_ = std::move(*library);
    fs::create_directory(temp_.path() / "in");
  }

  std::string Write(const std::string& relative, const std::string& text) {
    fs::create_directories((temp_.path() / relative).parent_path());
    return temp_.Write(relative, text);
  }

  ImportReport Import(const std::vector<std::string>& paths, const ImportOptions& options = {}) {
    return ImportMotionFiles(*library_, CollectMotionFiles(paths), options);
  }

  std::vector<std::string> ClipNames() {
    auto clips = library_->ListClips();
    EXPECT_TRUE(clips.ok()) << clips.status().ToString();
    std::vector<std::string> names;
    if (clips.ok()) {
      for (const ClipInfo& clip : *clips) names.push_back(clip.name);
    }
    return names;
  }

  size_t SkeletonCount() {
    auto skeletons = library_->ListSkeletons();
    EXPECT_TRUE(skeletons.ok()) << skeletons.status().ToString();
    return skeletons.ok() ? skeletons->size() : 0;
  }

  void ExpectCheckOk() {
    auto check = library_->Check();
    ASSERT_TRUE(check.ok()) << check.status().ToString();
    EXPECT_TRUE(check->ok()) << (check->problems.empty() ? "" : check->problems.front());
  }

  // Closes and reopens the library file, so that what follows reads what was committed.
  void Reopen() {
    library_.reset();
    auto library = Library::Open(temp_.File("lib.mkb"));
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    library_ = std::move(*library);
  }

  testing::TempDir temp_;
  std::unique_ptr<Library> library_;
};

TEST_F(LibraryImportTest, FolderWithABadFileKeepsTheGoodOnesAndStoresNothingOfTheBadOne) {
  const std::string good_a = Write("in/a_walk.bvh", WalkBvh(10));
  // The bad file has a skeleton of its own, so storing any of it would add a skeleton record.
  std::string broken = WalkBvh(4, /*extra_joint=*/true);
  broken += "0 90 0 0 0 0 0 0 0 0 0 0\n";  // a fifth frame line where Frames: says 4
  const std::string bad = Write("in/b_broken.bvh", broken);
  const std::string good_c = Write("in/c_walk.bvh", WalkBvh(20));
  const int bad_line = LineOf(broken, "3 90 0") + 1;  // the line after the fourth frame

  const ImportReport report = Import({(temp_.path() / "in").string()});
  Reopen();

  ASSERT_EQ(report.files.size(), 3u);
  EXPECT_EQ(report.files[0].path, good_a);
  EXPECT_EQ(report.files[1].path, bad);
  EXPECT_EQ(report.files[2].path, good_c);
  EXPECT_TRUE(report.files[0].ok) << report.files[0].error;
  EXPECT_TRUE(report.files[2].ok) << report.files[2].error;
  EXPECT_FALSE(report.files[1].ok);
  EXPECT_EQ(report.clips, 2);
  EXPECT_EQ(report.failed, 1);
  EXPECT_EQ(report.frames, 30);
  EXPECT_FALSE(report.ok());
  EXPECT_TRUE(report.commit_status.ok()) << report.commit_status.ToString();

  // The report names the file and the line, and the error is one line.
  const std::string& error = report.files[1].error;
  EXPECT_EQ(error.rfind(bad + ":" + std::to_string(bad_line) + ": ", 0), 0u) << error;
  EXPECT_NE(error.find("expected the end of the file after 4 frames"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;

  EXPECT_EQ(ClipNames(), (std::vector<std::string>{"a_walk", "c_walk"}));
  EXPECT_FALSE(library_->FindClip("b_broken").ok());
  EXPECT_EQ(SkeletonCount(), 1u);  // the two good files share one skeleton
  auto a = library_->FindClip("a_walk");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->frame_count, 10);
  EXPECT_EQ(a->source_file, "a_walk.bvh");
  ExpectCheckOk();
}

TEST_F(LibraryImportTest, FailureAfterTheSkeletonWasStoredLeavesNoSkeletonBehind) {
  // Two files with the same stem in different folders: the second has a new skeleton, which
  // is stored first, and then its clip name is taken. Its savepoint must undo the skeleton.
  ASSERT_TRUE(Import({Write("in/one/walk.bvh", WalkBvh(5))}).ok());
  ASSERT_EQ(SkeletonCount(), 1u);
  const std::string clash = Write("in/two/walk.bvh", WalkBvh(6, /*extra_joint=*/true));
  const ImportReport report = Import({clash});
  Reopen();
  ASSERT_EQ(report.files.size(), 1u);
  EXPECT_FALSE(report.files[0].ok);
  EXPECT_EQ(report.files[0].error.rfind(clash + ": ", 0), 0u) << report.files[0].error;
  EXPECT_NE(report.files[0].error.find("clip 'walk' already exists"), std::string::npos)
      << report.files[0].error;
  EXPECT_EQ(SkeletonCount(), 1u);
  auto walk = library_->FindClip("walk");
  ASSERT_TRUE(walk.ok());
  EXPECT_EQ(walk->frame_count, 5);
  EXPECT_EQ(walk->joint_count, 3);
  ExpectCheckOk();
}

TEST_F(LibraryImportTest, StopOnErrorStopsAtTheFirstFailureAndKeepsEarlierFiles) {
  const std::string good_a = Write("in/a.bvh", WalkBvh(3));
  const std::string bad = Write("in/b.bvh", BrokenBvh());
  Write("in/c.bvh", WalkBvh(4));
  ImportOptions options;
  options.stop_on_error = true;
  const ImportReport report = Import({(temp_.path() / "in").string()}, options);
  Reopen();
  ASSERT_EQ(report.files.size(), 2u);  // c.bvh was never tried
  EXPECT_TRUE(report.files[0].ok);
  EXPECT_FALSE(report.files[1].ok);
  EXPECT_EQ(report.files[1].error.rfind(
                bad + ":" + std::to_string(LineOf(BrokenBvh(), "oops")) + ": ", 0),
            0u)
      << report.files[1].error;
  EXPECT_NE(report.files[1].error.find("expected a number for value 12 of frame 3, found 'oops'"),
            std::string::npos)
      << report.files[1].error;
  EXPECT_TRUE(report.stopped_early);
  EXPECT_EQ(report.clips, 1);
  EXPECT_EQ(report.failed, 1);
  EXPECT_EQ(ClipNames(), (std::vector<std::string>{"a"}));
  ExpectCheckOk();
}

TEST_F(LibraryImportTest, WithoutStopOnErrorEveryFileIsTried) {
  Write("in/a.bvh", WalkBvh(3));
  Write("in/b.bvh", BrokenBvh());
  Write("in/c.bvh", WalkBvh(4));
  const ImportReport report = Import({(temp_.path() / "in").string()});
  EXPECT_EQ(report.files.size(), 3u);
  EXPECT_FALSE(report.stopped_early);
  EXPECT_EQ(ClipNames(), (std::vector<std::string>{"a", "c"}));
}

TEST_F(LibraryImportTest, ReimportingTheSameFilesIsUnchangedAndStoresNoDuplicate) {
  Write("in/a.bvh", WalkBvh(3));
  Write("in/b.bvh", WalkBvh(4));
  const std::string folder = (temp_.path() / "in").string();
  ASSERT_EQ(Import({folder}).clips, 2);
  auto before = library_->FindClip("a");
  ASSERT_TRUE(before.ok());

  const ImportReport again = Import({folder});
  Reopen();
  ASSERT_EQ(again.files.size(), 2u);
  for (const FileReport& file : again.files) {
    EXPECT_TRUE(file.ok) << file.error;
    EXPECT_TRUE(file.unchanged) << file.path;
  }
  EXPECT_EQ(again.unchanged, 2);
  EXPECT_EQ(again.clips, 0);
  EXPECT_TRUE(again.ok());
  EXPECT_EQ(ClipNames(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(SkeletonCount(), 1u);
  auto after = library_->FindClip("a");
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after->id, before->id);  // not rewritten
  ExpectCheckOk();
}

TEST_F(LibraryImportTest, ChangedFileWithTheSameNameFailsUnlessReplacing) {
  const std::string path = Write("in/a.bvh", WalkBvh(3));
  ASSERT_EQ(Import({path}).clips, 1);
  Write("in/a.bvh", WalkBvh(7));  // new content, same name

  const ImportReport refused = Import({path});
  ASSERT_EQ(refused.files.size(), 1u);
  EXPECT_FALSE(refused.files[0].ok);
  EXPECT_FALSE(refused.files[0].unchanged);
  EXPECT_EQ(refused.files[0].error.rfind(path + ": ", 0), 0u) << refused.files[0].error;
  EXPECT_NE(refused.files[0].error.find("already exists"), std::string::npos)
      << refused.files[0].error;
  auto kept = library_->FindClip("a");
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->frame_count, 3);

  ImportOptions replace;
  replace.replace = true;
  const ImportReport replaced = Import({path}, replace);
  Reopen();
  ASSERT_EQ(replaced.files.size(), 1u);
  EXPECT_TRUE(replaced.files[0].ok) << replaced.files[0].error;
  EXPECT_EQ(replaced.clips, 1);
  auto now = library_->FindClip("a");
  ASSERT_TRUE(now.ok());
  EXPECT_EQ(now->frame_count, 7);
  EXPECT_EQ(ClipNames(), (std::vector<std::string>{"a"}));
  ExpectCheckOk();
}

TEST_F(LibraryImportTest, NamePatternAndGroupPrefixSetGroupAndTags) {
  const std::string path = Write("in/walk_tired_001.bvh", WalkBvh(3));
  ImportOptions options;
  options.group = "mocap";
  options.tags = {{"source", "studio"}, {"style", "overridden"}};
  auto pattern = NamePattern::Parse("{group}_{style}_{_}");
  ASSERT_TRUE(pattern.ok());
  options.name_pattern = *pattern;
  const ImportReport report = Import({path}, options);
  Reopen();
  ASSERT_EQ(report.files.size(), 1u);
  ASSERT_TRUE(report.files[0].ok) << report.files[0].error;
  EXPECT_EQ(report.files[0].group, "mocap/walk");
  EXPECT_EQ(report.files[0].clip_name, "walk_tired_001");

  auto clip = library_->FindClip("walk_tired_001");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->group, "mocap/walk");
  // Pattern tags win over --tag ones; other --tag ones are kept.
  EXPECT_EQ(clip->tags,
            (std::map<std::string, std::string>{{"source", "studio"}, {"style", "tired"}}));
  auto in_group = library_->ListClips("mocap");
  ASSERT_TRUE(in_group.ok());
  EXPECT_EQ(in_group->size(), 1u);
  auto tree = library_->GroupTree("mocap/walk");
  ASSERT_TRUE(tree.ok()) << tree.status().ToString();
  EXPECT_EQ(tree->own_clips, 1);
}

TEST_F(LibraryImportTest, NameCaptureRenamesTheClip) {
  const std::string path = Write("in/dance__salsa.bvh", WalkBvh(3));
  ImportOptions options;
  options.name_pattern = *NamePattern::Parse("{group}__{name}");
  const ImportReport report = Import({path}, options);
  ASSERT_TRUE(report.ok()) << report.files[0].error;
  auto clip = library_->FindClip("salsa");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->group, "dance");
  EXPECT_EQ(clip->source_file, "dance__salsa.bvh");
}

TEST_F(LibraryImportTest, FileNameThatDoesNotMatchThePatternFailsNamingThePattern) {
  const std::string good = Write("in/walk_tired_001.bvh", WalkBvh(3));
  const std::string odd = Write("in/warmup.bvh", WalkBvh(3));
  ImportOptions options;
  options.name_pattern = *NamePattern::Parse("{group}_{style}_{_}");
  const ImportReport report = Import({(temp_.path() / "in").string()}, options);
  ASSERT_EQ(report.files.size(), 2u);
  ASSERT_EQ(report.files[1].path, odd);
  EXPECT_FALSE(report.files[1].ok);
  EXPECT_EQ(report.files[1].error,
            odd + ": file name 'warmup' does not match the pattern '{group}_{style}_{_}'");
  EXPECT_TRUE(report.files[0].ok) << report.files[0].error;
  EXPECT_EQ(ClipNames(), (std::vector<std::string>{"walk_tired_001"}));
}

TEST_F(LibraryImportTest, MissingPathIsReportedAsAFailure) {
  const std::string missing = (temp_.path() / "in" / "nope.bvh").string();
  const std::string good = Write("in/a.bvh", WalkBvh(3));
  const std::vector<std::string> files = CollectMotionFiles({missing, good});
  ASSERT_EQ(files, (std::vector<std::string>{missing, good}));
  const ImportReport report = ImportMotionFiles(*library_, files, {});
  ASSERT_EQ(report.files.size(), 2u);
  EXPECT_FALSE(report.files[0].ok);
  EXPECT_EQ(report.files[0].path, missing);
  EXPECT_EQ(report.files[0].error.rfind(missing + ": ", 0), 0u) << report.files[0].error;
  EXPECT_NE(report.files[0].error.find("No such file"), std::string::npos) << report.files[0].error;
  EXPECT_TRUE(report.files[1].ok);
  EXPECT_EQ(report.failed, 1);
  EXPECT_EQ(ClipNames(), (std::vector<std::string>{"a"}));
}

TEST_F(LibraryImportTest, ProgressIsCalledOncePerFile) {
  Write("in/a.bvh", WalkBvh(3));
  Write("in/b.bvh", BrokenBvh());
  std::vector<size_t> done;
  const ImportReport report =
      ImportMotionFiles(*library_, CollectMotionFiles({(temp_.path() / "in").string()}), {},
                        [&](const FileReport&, size_t d, size_t total, int64_t, int64_t) {
                          done.push_back(d);
                          EXPECT_EQ(total, 2u);
                        });
  EXPECT_EQ(done, (std::vector<size_t>{1, 2}));
  EXPECT_EQ(report.files.size(), 2u);
}

}  // namespace
}  // namespace motionkb
