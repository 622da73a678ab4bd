// Naming on import (issue 11, item 7): one-clip files named after the file whatever name they
// store, --name and --prefix, --group-from-path, skipped files counted with the reason, no rate
// for refused runs, skeletons named after the rig and renamed by admins. ImportMotionFiles and
// Library::RenameSkeleton directly, and the `motionkb` command line as a real process.

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/library_import.h"
#include "db/library.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Process;

// A three-joint walk in centimetres whose root joint is `root`; `extra` adds a joint, which
// makes a skeleton that cannot share a record with the others.
std::string WalkBvh(int frames, const std::string& root = "Hips", bool extra = false) {
  std::string text = "HIERARCHY\nROOT " + root +
                     "\n{\n  OFFSET 0 90 0\n"
                     "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                     "  JOINT Spine\n  {\n    OFFSET 0 20 0\n    CHANNELS 3 Zrotation Xrotation "
                     "Yrotation\n    End Site\n    {\n      OFFSET 0 60 0\n    }\n  }\n";
  if (extra) {
    text +=
        "  JOINT Head\n  {\n    OFFSET 0 70 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
        "    End Site\n    {\n      OFFSET 0 10 0\n    }\n  }\n";
  }
  text += "}\nMOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frames; ++f) {
    text += std::to_string(f) + " 90 0 0 0 0 " + std::to_string(f) + " 0 0" +
            (extra ? " 0 0 0" : "") + "\n";
  }
  return text;
}

class ImportNamingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    library_path_ = temp_.File("lib.mkb");
    auto library = Library::Open(library_path_);
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    library_ = std::move(*library);
  }

  std::string Write(const std::string& relative, const std::string& text) {
    fs::create_directories((temp_.path() / relative).parent_path());
    return temp_.Write(relative, text);
  }

  ImportReport Import(const std::vector<std::string>& paths, const ImportOptions& options = {}) {
    return ImportMotionFiles(*library_, FindMotionFiles(paths), options);
  }

  // Runs motionkb with `args` and --library `library`.
  Process Motionkb(std::vector<std::string> args, const std::string& library = "") {
    args.insert(args.end(), {"--library", library.empty() ? library_path_ : library});
    return testing::RunMotionkb(args, temp_);
  }

  std::vector<std::string> ClipNames(Library& library) {
    std::vector<std::string> names;
    auto clips = library.ListClips();
    EXPECT_TRUE(clips.ok()) << clips.status().ToString();
    if (clips.ok()) {
      for (const ClipInfo& clip : *clips) names.push_back(clip.group + "|" + clip.name);
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  testing::TempDir temp_;
  std::string library_path_;
  std::unique_ptr<Library> library_;
};

// ------------------------------------------------------------------ the naming rule

TEST_F(ImportNamingTest, OneClipJsonAndGlbFilesAreNamedAfterTheFileNotTheNameTheyStore) {
  // A clip written as JSON and GLB (each storing the name 'walk'), then copied under two other
  // names: imported into a fresh library, each copy is a clip of its own, named after its file.
  ASSERT_EQ(Motionkb({"import", Write("src/walk.bvh", WalkBvh(8))}).exit_code, 0);
  ASSERT_EQ(Motionkb({"export", "walk", "-o", temp_.File("walk.json")}).exit_code, 0);
  ASSERT_EQ(Motionkb({"export", "walk", "-o", temp_.File("walk.glb")}).exit_code, 0);
  fs::create_directory(temp_.path() / "copies");
  for (const char* name : {"walk_tired.json", "walk_happy.json"}) {
    fs::copy_file(temp_.File("walk.json"), temp_.path() / "copies" / name);
  }
  for (const char* name : {"walk_tired.glb", "walk_happy.glb"}) {
    fs::copy_file(temp_.File("walk.glb"), temp_.path() / "copies" / name);
  }
  for (const char* ext : {"json", "glb"}) {
    const std::string fresh = temp_.File(std::string("fresh-") + ext + ".mkb");
    const Process out = Motionkb({"import", temp_.File(std::string("copies/walk_tired.") + ext),
                                  temp_.File(std::string("copies/walk_happy.") + ext),
                                  temp_.File(std::string("walk.") + ext)},
                                 fresh);
    ASSERT_EQ(out.exit_code, 0) << out.out << out.err;
    EXPECT_NE(
        out.err.find("the file names its clip 'walk'; it is named 'walk_tired' after the file"),
        std::string::npos)
        << out.err;
    auto library = Library::Open(fresh);
    ASSERT_TRUE(library.ok());
    EXPECT_EQ(ClipNames(**library),
              (std::vector<std::string>{"|walk", "|walk_happy", "|walk_tired"}))
        << ext;
  }
}

TEST_F(ImportNamingTest, SeveralClipFilesKeepTheirAnimationNamesAndThePrefixGoesBeforeEach) {
  ASSERT_EQ(
      Motionkb({"import", Write("src/walk.bvh", WalkBvh(8)), Write("src/run.bvh", WalkBvh(6))})
          .exit_code,
      0);
  ASSERT_EQ(Motionkb({"export", "walk", "run", "-o", temp_.File("both.glb")}).exit_code, 0);
  const std::string fresh = temp_.File("fresh.mkb");
  const Process kept = Motionkb({"import", temp_.File("both.glb")}, fresh);
  ASSERT_EQ(kept.exit_code, 0) << kept.out << kept.err;
  const Process prefixed = Motionkb({"import", temp_.File("both.glb"), "--prefix", "b_"}, fresh);
  ASSERT_EQ(prefixed.exit_code, 0) << prefixed.out << prefixed.err;
  auto library = Library::Open(fresh);
  ASSERT_TRUE(library.ok());
  EXPECT_EQ(ClipNames(**library), (std::vector<std::string>{"|b_run", "|b_walk", "|run", "|walk"}));
  // --name names one clip: a file of two fails, saying to use a prefix, and stores nothing.
  const Process named = Motionkb({"import", temp_.File("both.glb"), "--name", "x"}, fresh);
  EXPECT_EQ(named.exit_code, 1) << named.out << named.err;
  EXPECT_NE(named.out.find("holds 2 clips and a name ('x') names one; use a prefix"),
            std::string::npos)
      << named.out;
  EXPECT_EQ(ClipNames(**library).size(), 4u);
}

TEST_F(ImportNamingTest, NameNamesTheClipOfOneFileAndAPatternCaptureLosesToIt) {
  const std::string file = Write("in/dataset-1_walk_tired_001.bvh", WalkBvh(5));
  ImportOptions options;
  options.name_pattern = NamePattern::Parse("dataset-1_{group}_{name}_{_}").value();
  options.name = "tired walk";
  options.prefix = "bandai ";
  const ImportReport report = Import({file}, options);
  ASSERT_TRUE(report.ok()) << (report.files.empty() ? "" : report.files.front().error);
  EXPECT_EQ(ClipNames(*library_), (std::vector<std::string>{"walk|bandai tired walk"}));
}

TEST_F(ImportNamingTest, NameIsRefusedForAFolderOrSeveralFilesBeforeAnythingIsRead) {
  Write("in/a.bvh", WalkBvh(4));
  const std::string b = Write("in/b.bvh", WalkBvh(4));
  ImportOptions options;
  options.name = "one";
  const ImportReport folder = Import({temp_.File("in")}, options);
  EXPECT_FALSE(folder.ok());
  EXPECT_EQ(folder.commit_status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(folder.commit_status.message().find("use a prefix"), std::string::npos)
      << folder.commit_status.message();
  EXPECT_TRUE(folder.files.empty());
  // A folder of one file is still a folder: --name is for a file named to the import.
  Write("one/only.bvh", WalkBvh(4));
  EXPECT_FALSE(Import({temp_.File("one")}, options).ok());
  EXPECT_FALSE(Import({b, temp_.File("in/a.bvh")}, options).ok());
  EXPECT_TRUE(ClipNames(*library_).empty());

  // The command line: a wrong command line (exit 2), nothing created.
  const std::string other = temp_.File("other.mkb");
  const Process cli = Motionkb({"import", temp_.File("one"), "--name", "one"}, other);
  EXPECT_EQ(cli.exit_code, 2) << cli.out << cli.err;
  EXPECT_NE(cli.err.find("was found in a folder; use a prefix for folders"), std::string::npos)
      << cli.err;
  EXPECT_FALSE(fs::exists(other));
}

TEST_F(ImportNamingTest, AnInvalidNameOrAPrefixThatMakesAnInvalidNameIsRefused) {
  const std::string file = Write("in/walk.bvh", WalkBvh(4));
  for (const std::string& bad : {std::string("#7"), std::string("a/b"), std::string("\xff")}) {
    ImportOptions named;
    named.name = bad;
    const ImportReport report = Import({file}, named);
    EXPECT_EQ(report.commit_status.code(), StatusCode::kInvalidArgument) << bad;
    ImportOptions prefixed;
    prefixed.prefix = bad;
    EXPECT_EQ(Import({file}, prefixed).commit_status.code(), StatusCode::kInvalidArgument) << bad;
  }
  // A prefix that is fine alone but makes this file's name too long: the file fails naming the
  // prefix, and nothing of it is stored.
  ImportOptions long_prefix;
  long_prefix.prefix = std::string(197, 'p');
  const ImportReport report = Import({file}, long_prefix);
  ASSERT_EQ(report.files.size(), 1u);
  EXPECT_FALSE(report.files.front().ok);
  EXPECT_NE(report.files.front().error.find("the prefix 'ppp"), std::string::npos)
      << report.files.front().error;
  EXPECT_NE(report.files.front().error.find("at most 200"), std::string::npos)
      << report.files.front().error;
  EXPECT_TRUE(ClipNames(*library_).empty());
  auto skeletons = library_->ListSkeletons();
  EXPECT_TRUE(skeletons->empty()) << "the failed file left its skeleton behind";

  const Process cli = Motionkb({"import", file, "--prefix", "#"});
  EXPECT_EQ(cli.exit_code, 2) << cli.out << cli.err;
  EXPECT_NE(cli.err.find("the prefix '#' cannot start a clip name"), std::string::npos) << cli.err;
}

// ------------------------------------------------------------------ groups from folders

TEST_F(ImportNamingTest, GroupFromPathKeepsSubFoldersBelowTheGroupAndAboveACapture) {
  Write("takes/walk/back/w_tired_01.bvh", WalkBvh(4));
  Write("takes/walk/w_normal_02.bvh", WalkBvh(4));
  Write("takes/top_normal_03.bvh", WalkBvh(4));
  ImportOptions flat;
  flat.group = "studio";
  ASSERT_TRUE(Import({temp_.File("takes")}, flat).ok());
  EXPECT_EQ(
      ClipNames(*library_),
      (std::vector<std::string>{"studio|top_normal_03", "studio|w_normal_02", "studio|w_tired_01"}))
      << "without the flag, sub-folders are flattened (as before)";

  auto fresh = Library::Open(temp_.File("fresh.mkb"));
  ASSERT_TRUE(fresh.ok());
  ImportOptions kept;
  kept.group = "studio";
  kept.group_from_path = true;
  kept.name_pattern = NamePattern::Parse("{_}_{group}_{_}").value();
  const ImportReport report =
      ImportMotionFiles(**fresh, FindMotionFiles({temp_.File("takes")}), kept);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(ClipNames(**fresh), (std::vector<std::string>{"studio/normal|top_normal_03",
                                                          "studio/walk/back/tired|w_tired_01",
                                                          "studio/walk/normal|w_normal_02"}));
}

TEST_F(ImportNamingTest, GroupFromPathFailsAFileWhoseFolderIsNoGroupName) {
  Write("takes/bad\x01name/a.bvh", WalkBvh(4));
  Write("takes/good/b.bvh", WalkBvh(4));
  ImportOptions options;
  options.group_from_path = true;
  const ImportReport report = Import({temp_.File("takes")}, options);
  EXPECT_EQ(report.failed, 1);
  EXPECT_EQ(report.clips, 1);
  ASSERT_EQ(report.files.size(), 2u);
  EXPECT_NE(report.files[0].error.find("control character"), std::string::npos)
      << report.files[0].error;
  EXPECT_EQ(ClipNames(*library_), (std::vector<std::string>{"good|b"}));
}

// ------------------------------------------------------------------ skipped files and rates

TEST_F(ImportNamingTest, SkippedFilesAreCountedWithTheReason) {
  Write("mixed/a.bvh", WalkBvh(4));
  Write("mixed/readme.txt", "not motion");
  Write("mixed/sub/clip.json", "{}");
  Write("mixed/sub/table.csv", "frame,joint\n");
  Write("mixed/body.skeleton.json", "{}");
  const ImportReport report = Import({temp_.File("mixed")});
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report.clips, 1);
  ASSERT_EQ(report.skipped.size(), 4u);
  EXPECT_EQ(fs::path(report.skipped[0].path).filename(), "body.skeleton.json");
  EXPECT_NE(report.skipped[0].reason.find("imported only when named"), std::string::npos);
  EXPECT_EQ(fs::path(report.skipped[1].path).filename(), "readme.txt");
  EXPECT_EQ(report.skipped[1].reason, "not a motion file (.bvh, .gltf, .glb)");
  EXPECT_EQ(fs::path(report.skipped[2].path).filename(), "clip.json");
  EXPECT_EQ(fs::path(report.skipped[3].path).filename(), "table.csv");

  const Process text = Motionkb({"import", temp_.File("mixed")}, temp_.File("cli.mkb"));
  ASSERT_EQ(text.exit_code, 0) << text.out << text.err;
  EXPECT_NE(text.out.find(", 0 failed, 4 skipped\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("skipped 1: not a motion file (.bvh, .gltf, .glb): "), std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("skipped 3: a CSV or JSON file found in a folder"), std::string::npos)
      << text.out;
  // A skeleton document named to the import is read and skipped: counted too.
  const Process doc_only =
      Motionkb({"import", temp_.File("mixed/a.bvh"), Write("docs/h.skeleton.json", "{}"), "--json"},
               temp_.File("json.mkb"));
  ASSERT_EQ(doc_only.exit_code, 0) << doc_only.out << doc_only.err;
  const json out = json::parse(doc_only.out);
  EXPECT_EQ(out["skipped"], 1);
  EXPECT_EQ(out["skipped_files"][0]["file"], temp_.File("docs/h.skeleton.json"));
  EXPECT_NE(out["skipped_files"][0]["reason"].get<std::string>().find("a skeleton document"),
            std::string::npos);
}

TEST_F(ImportNamingTest, ARunOfRefusedFilesPrintsNoRate) {
  std::string broken = WalkBvh(4);
  broken.resize(broken.size() - 30);
  const Process refused =
      Motionkb({"import", Write("bad/one.bvh", broken), Write("bad/two.bvh", "HIERARCHY\n")});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.out.find(": 0 clips, 0 frames, "), std::string::npos) << refused.out;
  EXPECT_EQ(refused.out.find("MB/s"), std::string::npos) << refused.out;
  const ImportReport report = Import({temp_.File("bad")});
  EXPECT_EQ(report.failed, 2);
  EXPECT_GT(report.bytes, 0);
  EXPECT_EQ(report.bytes_read, 0);
  EXPECT_FALSE(report.megabytes_per_second());
  // A run that read a file has one, over that file's bytes alone.
  const Process good = Motionkb({"import", Write("good/a.bvh", WalkBvh(30)), temp_.File("bad")});
  EXPECT_NE(good.out.find(" MB/s), 2 failed"), std::string::npos) << good.out;
}

// ------------------------------------------------------------------ skeleton names

TEST_F(ImportNamingTest, SkeletonsAreNamedAfterTheirRootJointNotTheFirstFile) {
  ASSERT_TRUE(Import({Write("in/dataset-1_walk_normal_001.bvh", WalkBvh(4, "joint_Root"))}).ok());
  ASSERT_TRUE(Import({Write("in/run.bvh", WalkBvh(4, "Hips", true))}).ok());
  auto skeletons = library_->ListSkeletons();
  ASSERT_TRUE(skeletons.ok());
  ASSERT_EQ(skeletons->size(), 2u);
  EXPECT_EQ((*skeletons)[0].name, "joint_Root");
  EXPECT_EQ((*skeletons)[1].name, "Hips");
}

TEST_F(ImportNamingTest, RenameSkeletonChecksTheNameAndRefusesATakenOne) {
  ASSERT_TRUE(
      Import({Write("in/a.bvh", WalkBvh(4)), Write("in/b.bvh", WalkBvh(4, "Hips", true))}).ok());
  ASSERT_TRUE(library_->RenameSkeleton(1, "studio body").ok());
  EXPECT_EQ(library_->GetSkeleton(1)->name, "studio body");
  EXPECT_TRUE(library_->RenameSkeleton(1, "studio body").ok()) << "its own name is not taken";
  const Status taken = library_->RenameSkeleton(2, "studio body");
  EXPECT_EQ(taken.code(), StatusCode::kAlreadyExists);
  EXPECT_NE(taken.message().find("skeleton #1 is already named 'studio body'"), std::string::npos)
      << taken.message();
  for (const std::string& bad :
       {std::string(""), std::string("#2"), std::string("a/b"), std::string("caf\xe9"),
        std::string("tab\there"), std::string(201, 'x')}) {
    EXPECT_EQ(library_->RenameSkeleton(2, bad).code(), StatusCode::kInvalidArgument) << bad;
  }
  EXPECT_EQ(library_->RenameSkeleton(99, "x").code(), StatusCode::kNotFound);
  EXPECT_EQ(library_->GetSkeleton(2)->name, "Hips");
  auto check = library_->Check();
  ASSERT_TRUE(check.ok());
  EXPECT_TRUE(check->ok());
}

TEST_F(ImportNamingTest, SkeletonCommandsListAndRename) {
  ASSERT_EQ(Motionkb({"import", Write("in/a.bvh", WalkBvh(4)),
                      Write("in/b.bvh", WalkBvh(4, "Hips", true))})
                .exit_code,
            0);
  // Two records are named Hips: the name is ambiguous, the id or a clip names one.
  const Process ambiguous = Motionkb({"skeleton", "rename", "Hips", "body"});
  EXPECT_EQ(ambiguous.exit_code, 1);
  EXPECT_NE(ambiguous.err.find("several skeletons are named 'Hips'"), std::string::npos)
      << ambiguous.err;
  const Process by_clip = Motionkb({"skeleton", "rename", "b", "tall body"});
  ASSERT_EQ(by_clip.exit_code, 0) << by_clip.err;
  EXPECT_EQ(by_clip.out, "skeleton #2 'Hips' renamed 'tall body'\n");
  const Process by_id = Motionkb({"skeleton", "rename", "#1", "body", "--json"});
  ASSERT_EQ(by_id.exit_code, 0) << by_id.err;
  EXPECT_EQ(json::parse(by_id.out), (json{{"id", 1}, {"name", "body"}, {"previous_name", "Hips"}}));
  const Process taken = Motionkb({"skeleton", "rename", "body", "tall body"});
  EXPECT_EQ(taken.exit_code, 1);
  EXPECT_NE(taken.err.find("skeleton #2 is already named 'tall body'"), std::string::npos)
      << taken.err;
  const Process not_utf8 = Motionkb({"skeleton", "rename", "body", "bad\xff"});
  EXPECT_EQ(not_utf8.exit_code, 1);
  EXPECT_NE(not_utf8.err.find("UTF-8"), std::string::npos) << not_utf8.err;
  const Process ls = Motionkb({"skeleton", "ls", "--json"});
  ASSERT_EQ(ls.exit_code, 0) << ls.err;
  const json list = json::parse(ls.out);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0]["name"], "body");
  EXPECT_EQ(list[0]["clips"], 1);
  EXPECT_EQ(list[1]["name"], "tall body");
  EXPECT_EQ(list[1]["joints"], 3);
  // A renamed skeleton is found by its name.
  EXPECT_EQ(Motionkb({"feet", "tall body"}).exit_code, 0);
}

}  // namespace
}  // namespace motionkb
