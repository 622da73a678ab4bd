// The library's text rules: UTF-8 (base/utf8.h), the name character set (motion/names.h), and the
// store refusing what breaks them while `check` finds and `repair` fixes rows that an older
// build stored.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "base/utf8.h"
#include "db/library.h"
#include "motion/names.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using testing::TempDir;

TEST(Utf8Test, FindsTheFirstByteOfEveryKindOfIllFormedSequence) {
  EXPECT_FALSE(InvalidUtf8Offset(""));
  EXPECT_FALSE(InvalidUtf8Offset("walk_normal_001"));
  EXPECT_FALSE(InvalidUtf8Offset("caf\xC3\xA9 \xE6\xAD\xA9 \xF0\x9F\x9A\xB6"));  // é 歩 🚶
  EXPECT_FALSE(InvalidUtf8Offset("\xF4\x8F\xBF\xBF"));                           // U+10FFFF
  struct Case {
    std::string text;
    size_t offset;
  };
  for (const Case& c : {Case{"ab\xFF", 2}, Case{"caf\xE9", 3}, Case{"\x80", 0},
                        Case{"a\xC0\x80", 1},         // overlong NUL
                        Case{"\xE0\x80\xAF", 0},      // overlong '/'
                        Case{"x\xED\xA0\x80", 1},     // a surrogate
                        Case{"\xF4\x90\x80\x80", 0},  // above U+10FFFF
                        Case{"ok\xE2\x82", 2},        // cut short
                        Case{"\xC3\xA9\xC3", 2}}) {   // a valid é, then a lead byte alone
    SCOPED_TRACE(QuoteForMessage(c.text));
    ASSERT_TRUE(InvalidUtf8Offset(c.text));
    EXPECT_EQ(*InvalidUtf8Offset(c.text), c.offset);
  }
  const Status status = CheckUtf8("ab\xFF", "clip name");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(), "clip name is not valid UTF-8 (byte 2 is 0xFF)");
}

TEST(Utf8Test, Latin1ReadingKeepsValidSequencesAndIsValid) {
  EXPECT_EQ(Utf8FromLatin1Bytes("caf\xE9"), "caf\xC3\xA9");              // Latin-1 café
  EXPECT_EQ(Utf8FromLatin1Bytes("caf\xC3\xA9"), "caf\xC3\xA9");          // already UTF-8
  EXPECT_EQ(Utf8FromLatin1Bytes("\xC3\xA9/\xFF"), "\xC3\xA9/\xC3\xBF");  // mixed: each kept
  for (int b = 0x80; b <= 0xFF; ++b) {
    const std::string text(1, static_cast<char>(b));
    EXPECT_FALSE(InvalidUtf8Offset(Utf8FromLatin1Bytes(text))) << b;
  }
  EXPECT_EQ(QuoteForMessage("a\xFF"
                            "b"),
            "a\\xFFb");
  EXPECT_EQ(QuoteForMessage("caf\xC3\xA9"), "caf\xC3\xA9");
}

TEST(NamesTest, ClipNamesFollowTheDocumentedCharacterSet) {
  for (const std::string ok : {"walk_normal_001", "caf\xC3\xA9 take 2", "a.b", "x#1", "..a"}) {
    EXPECT_TRUE(CheckClipName(ok).ok()) << ok;
  }
  struct Case {
    std::string name;
    std::string says;
  };
  for (const Case& c :
       {Case{"", "empty"}, Case{"../../x", "'/'"}, Case{"/etc/passwd", "'/'"}, Case{"a\\b", "'\\'"},
        Case{".", "may not be"}, Case{"..", "may not be"}, Case{"#45", "names clips by id"},
        Case{"tab\there", "control character"}, Case{"bad\xFF", "not valid UTF-8 (byte 3 is 0xFF)"},
        Case{std::string(kMaxNameBytes + 1, 'a'), "at most 200"}}) {
    SCOPED_TRACE(QuoteForMessage(c.name));
    const Status status = CheckClipName(c.name);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(status.message().find(c.says), std::string::npos) << status.message();
  }
  EXPECT_FALSE(CheckTag("style", "tired\xFF").ok());
  EXPECT_FALSE(CheckTag("st\xFFyle", "tired").ok());
  EXPECT_TRUE(CheckTag("style",
                       "m\xC3\xBC"
                       "de")
                  .ok());
  EXPECT_FALSE(CheckDescription("a\xFF", "group description").ok());
  EXPECT_TRUE(CheckDescription("two\nlines\tand a tab", "group description").ok());
}

TEST(NamesTest, SafeFileStemsNeverLeaveTheFolder) {
  for (const std::string& name :
       std::vector<std::string>{"../../x", "/etc/passwd", "..", ".", "a/b/c", "..\\..\\x", "",
                                "caf\xE9", "q\"uote", std::string(400, 'z')}) {
    SCOPED_TRACE(QuoteForMessage(name));
    const std::string stem = SafeFileStem(name);
    EXPECT_FALSE(stem.empty());
    EXPECT_EQ(stem.find('/'), std::string::npos);
    EXPECT_EQ(stem.find('\\'), std::string::npos);
    EXPECT_EQ(stem.find('"'), std::string::npos);
    EXPECT_NE(stem.front(), '.');
    EXPECT_LE(stem.size(), kMaxNameBytes);
    EXPECT_FALSE(InvalidUtf8Offset(stem));
  }
  EXPECT_EQ(SafeFileStem("walk_normal_001"), "walk_normal_001");
  EXPECT_EQ(SafeFileStem("locomotion/walk"), "locomotion_walk");
}

Skeleton TwoJoints(const std::string& child_name = "Spine") {
  Skeleton skeleton;
  skeleton.name = "two";
  skeleton.joints.push_back({"Hips", -1, {0.0f, 0.9f, 0.0f}, std::nullopt});
  skeleton.joints.push_back({child_name, 0, {0.0f, 0.1f, 0.0f}, std::nullopt});
  return skeleton;
}

Clip TwoFrames(int64_t skeleton_id, const std::string& name) {
  Clip clip;
  clip.name = name;
  clip.group = "g";
  clip.skeleton_id = skeleton_id;
  clip.fps = 30.0;
  clip.joint_count = 2;
  clip.root_positions = {{0.0f, 0.9f, 0.0f}, {0.0f, 0.9f, 0.01f}};
  clip.rotations.assign(4, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  return clip;
}

TEST(TextRulesLibraryTest, TheStoreRefusesBadTextAndStoresNothing) {
  TempDir dir;
  auto library = Library::Open(dir.File("lib.mkb"));
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  EXPECT_FALSE((*library)->PutSkeleton(TwoJoints("Sp\xFFine")).ok());
  auto skeleton = (*library)->PutSkeleton(TwoJoints());
  ASSERT_TRUE(skeleton.ok());

  Clip bad_name = TwoFrames(*skeleton, "bad\xFF");
  Clip bad_tag = TwoFrames(*skeleton, "tagged");
  bad_tag.tags["style"] = "\xFF";
  Clip bad_group = TwoFrames(*skeleton, "grouped");
  bad_group.group = "loco/\xFF";
  Clip bad_description = TwoFrames(*skeleton, "described");
  bad_description.description = "caf\xE9";
  Clip path_name = TwoFrames(*skeleton, "../../x");
  for (const Clip* clip : {&bad_name, &bad_tag, &bad_group, &bad_description, &path_name}) {
    auto put = (*library)->PutClip(*clip);
    EXPECT_EQ(put.status().code(), StatusCode::kInvalidArgument) << QuoteForMessage(clip->name);
  }
  EXPECT_FALSE((*library)->CreateGroup("g\xFF").ok());
  EXPECT_FALSE((*library)->SetGroupDescription("", "x\xFF").ok());
  EXPECT_FALSE((*library)->AddToken("t\xFF", "reader", "sha256:00").ok());
  auto good = (*library)->PutClip(TwoFrames(*skeleton, "good"));
  ASSERT_TRUE(good.ok()) << good.status().ToString();
  EXPECT_EQ((*library)->RenameClip(*good, "..").code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE((*library)->UpdateTags(*good, {{"k", "v\xFF"}}, {}).ok());

  auto clips = (*library)->ListClips("");
  ASSERT_TRUE(clips.ok());
  ASSERT_EQ(clips->size(), 1u);
  EXPECT_EQ(clips->front().name, "good");
  EXPECT_TRUE(clips->front().tags.empty());
  auto report = (*library)->Check();
  ASSERT_TRUE(report.ok());
  EXPECT_TRUE(report->ok()) << report->problems.front();
}

// Rows an older build stored (written here behind the library's back, as it would have).
void ExecRaw(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
      << (error ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

TEST(TextRulesLibraryTest, CheckFindsStoredBadTextAndRepairFixesIt) {
  TempDir dir;
  const std::string path = dir.File("lib.mkb");
  int64_t clip_id = 0, other_id = 0;
  {
    auto library = Library::Open(path);
    ASSERT_TRUE(library.ok());
    auto skeleton = (*library)->PutSkeleton(TwoJoints());
    ASSERT_TRUE(skeleton.ok());
    Clip clip = TwoFrames(*skeleton, "cafe-latin1");
    clip.tags["style"] = "tired";
    auto id = (*library)->PutClip(clip);
    ASSERT_TRUE(id.ok());
    clip_id = *id;
    // The name the Latin-1 one becomes once repaired is taken: repair must pick another.
    auto other = (*library)->PutClip(TwoFrames(*skeleton, "caf\xC3\xA9"));
    ASSERT_TRUE(other.ok());
    other_id = *other;
  }
  ExecRaw(path,
          "UPDATE clips SET name = CAST(x'636166e9' AS TEXT), source_file = "
          "CAST(x'636166e92e627668' AS TEXT) WHERE id = " +
              std::to_string(clip_id) +
              "; UPDATE clip_tags SET value = CAST(x'ff' AS TEXT);"
              " UPDATE groups SET description = CAST(x'41e942' AS TEXT) WHERE path = 'g';");
  auto library = Library::Open(path);
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  auto before = (*library)->Check();
  ASSERT_TRUE(before.ok());
  ASSERT_EQ(before->problems.size(), 4u);
  EXPECT_NE(before->problems[0].find("clip #" + std::to_string(clip_id) +
                                     " name 'caf\\xE9' is "
                                     "not valid UTF-8 (byte 3 is 0xE9)"),
            std::string::npos)
      << before->problems[0];

  auto changed = (*library)->RepairText();
  ASSERT_TRUE(changed.ok()) << changed.status().ToString();
  EXPECT_EQ(changed->size(), 4u);
  auto after = (*library)->Check();
  ASSERT_TRUE(after.ok());
  EXPECT_TRUE(after->ok()) << after->problems.front();
  auto repaired = (*library)->GetClipInfo(clip_id);
  ASSERT_TRUE(repaired.ok());
  EXPECT_EQ(repaired->name, "caf\xC3\xA9 (repaired)");
  EXPECT_EQ(repaired->source_file, "caf\xC3\xA9.bvh");
  EXPECT_EQ(repaired->tags.at("style"), "\xC3\xBF");
  auto untouched = (*library)->GetClipInfo(other_id);
  ASSERT_TRUE(untouched.ok());
  EXPECT_EQ(untouched->name, "caf\xC3\xA9");
  // Full-text search follows the repaired name (the FTS triggers saw the update).
  auto found = (*library)->FindClip("caf\xC3\xA9 (repaired)");
  EXPECT_TRUE(found.ok());
  auto again = (*library)->RepairText();
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->empty());
}

}  // namespace
}  // namespace motionkb
