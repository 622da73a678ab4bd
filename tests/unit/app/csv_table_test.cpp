// CSV joint-angle tables: the documented columns, long and wide layouts in every Euler order,
// round trips, errors with line numbers, and import through the library (skeleton lookup).

#include "importers/csv_table.h"

#include <gtest/gtest.h>

#include "app/library_import.h"
#include "db/library.h"
#include "exporters/csv_writer.h"
#include "tests/support/gltf_test_fixtures.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using testing::SyntheticClip;

CsvExportOptions Csv(EulerOrder order, CsvLayout layout) {
  CsvExportOptions options;
  options.order = order;
  options.layout = layout;
  return options;
}

std::string FirstLines(const std::string& text, int lines) {
  size_t end = 0;
  for (int i = 0; i < lines && end != std::string::npos; ++i) end = text.find('\n', end + 1);
  return text.substr(0, end);
}

TEST(CsvTable, LongLayoutHasTheDocumentedColumnsInTheChosenOrder) {
  ImportedMotion motion = SyntheticClip("walk", 3);
  motion.clip.rotations.assign(15, glm::quat(1, 0, 0, 0));
  // Hips turned 90 degrees about Y at frame 1.
  motion.clip.rotations[5] = QuatFromEuler(EulerOrder::kZXY, {0.0f, 0.0f, 1.5707963f});
  std::string text;
  ASSERT_TRUE(
      WriteCsvTable(motion.skeleton, motion.clip, Csv(EulerOrder::kZXY, CsvLayout::kLong), text)
          .ok());
  EXPECT_EQ(FirstLines(text, 3),
            "frame,time,joint,rz_deg,rx_deg,ry_deg,tx_m,ty_m,tz_m\n"
            "0,0,Hips,0,0,0,0,0.9,0\n"
            "0,0,Spine,0,0,0,,,");
  const size_t row = text.find("\n1,0.03333333333333333,Hips,0,0,");
  ASSERT_NE(row, std::string::npos) << text;
  EXPECT_NEAR(std::stod(text.substr(row + 32)), 90.0, 1e-4) << text.substr(row, 60);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + 3 * 5);

  std::string xyz;
  ASSERT_TRUE(
      WriteCsvTable(motion.skeleton, motion.clip, Csv(EulerOrder::kYXZ, CsvLayout::kWide), xyz)
          .ok());
  EXPECT_EQ(FirstLines(xyz, 1),
            "frame,time,Hips.tx_m,Hips.ty_m,Hips.tz_m,Hips.ry_deg,Hips.rx_deg,Hips.rz_deg,"
            "Spine.ry_deg,Spine.rx_deg,Spine.rz_deg,Head.ry_deg,Head.rx_deg,Head.rz_deg,"
            "LeftLeg.ry_deg,LeftLeg.rx_deg,LeftLeg.rz_deg,RightLeg.ry_deg,RightLeg.rx_deg,"
            "RightLeg.rz_deg");
  EXPECT_EQ(std::count(xyz.begin(), xyz.end(), '\n'), 1 + 3);
}

TEST(CsvTable, EveryOrderAndLayoutRoundTripsWithinATenthOfAMillimetre) {
  for (const bool translations : {false, true}) {
    ImportedMotion motion = SyntheticClip("round", 25, 120.0, translations);
    motion.skeleton.joints[3].name = "Left, \"Leg\"";  // quoting
    for (int o = 0; o < 6; ++o) {
      for (const CsvLayout layout : {CsvLayout::kLong, CsvLayout::kWide}) {
        SCOPED_TRACE(::testing::Message()
                     << "order " << o << " wide " << (layout == CsvLayout::kWide)
                     << " translations " << translations);
        std::string text;
        ASSERT_TRUE(WriteCsvTable(motion.skeleton, motion.clip,
                                  Csv(static_cast<EulerOrder>(o), layout), text)
                        .ok());
        auto names = CsvJointNames(text, "round.csv");
        ASSERT_TRUE(names.ok()) << names.status().ToString();
        EXPECT_EQ(names->size(), 5u);
        EXPECT_EQ((*names)[3], "Left, \"Leg\"");
        auto back = ParseCsvTable(text, "some/dir/round.csv", motion.skeleton);
        ASSERT_TRUE(back.ok()) << back.status().ToString();
        const Clip& clip = back->clip;
        EXPECT_EQ(clip.name, "round");
        EXPECT_EQ(clip.source_file, "round.csv");
        EXPECT_NEAR(clip.fps, 120.0, 1e-9);
        EXPECT_EQ(clip.has_translations(), translations);
        EXPECT_LT(testing::MaxWorldDistanceMm(motion.skeleton, motion.clip, back->skeleton, clip),
                  0.1);
        for (size_t i = 0; i < clip.rotations.size(); ++i) {
          ASSERT_GT(std::abs(glm::dot(clip.rotations[i], motion.clip.rotations[i])), 1 - 1e-6f);
        }
      }
    }
  }
}

struct BadTable {
  const char* text;
  const char* error;
};

TEST(CsvTable, BadTablesFailNamingTheLineAndTheField) {
  const ImportedMotion motion = SyntheticClip("x", 2);
  const std::string head = "frame,time,joint,rz_deg,rx_deg,ry_deg,tx_m,ty_m,tz_m\n";
  const std::vector<BadTable> cases = {
      {"", "t.csv: the table is empty"},
      {"frame,joint\n", "t.csv:1: expected a header starting 'frame,time', found 'frame'"},
      {"frame,time,joint,rz_deg,rx_deg,rz_deg,tx_m,ty_m,tz_m\n",
       "t.csv:1: columns 4 to 6 must be rx_deg, ry_deg and rz_deg in an Euler order"},
      {"frame,time,Hips.rz_deg,Hips.rx_deg\n",
       "t.csv:1: joint 'Hips' needs rx_deg, ry_deg and rz_deg columns in an Euler order at column "
       "3"},
      {"frame,time,Hips.rz_deg,Hips.rx_deg,Hips.ry_deg,Head.rx_deg,Head.ry_deg,Head.rz_deg\n",
       "t.csv:1: joint 'Head' lists its angles in another order than the joints before it"},
      {"frame,time,Hips.rz_deg,Hips.rx_deg,Hips.ry_deg,Tail.rz_deg,Tail.rx_deg,Tail.ry_deg\n",
       "t.csv:1: joint 'Tail' is not in skeleton 'synthetic five'"},
      {"@0,0,Hips,0,0,0,0,1,0\n0,0,Tail,0,0,0,,,\n", "t.csv:3: joint 'Tail' is not in skeleton"},
      {"@0,0,Hips,0,0,0,0,1,0\n0,0,Hips,0,0,0,0,1,0\n",
       "t.csv:3: frame 0 has two rows for joint 'Hips'"},
      {"@0,0,Hips,0,0,zero,0,1,0\n", "t.csv:2: expected an angle in degrees, found 'zero'"},
      {"@0,0,Hips,0,0,0,,,\n", "t.csv:2: the root joint's row needs tx_m, ty_m and tz_m"},
      {"@0,0,Hips,0,0,0,0,1\n", "t.csv:2: expected 9 fields, found 8"},
      {"@0,0,Hips,0,0,0,0,1,0\n2,0.1,Hips,0,0,0,0,1,0\n",
       "t.csv:3: expected frame 1, found frame 2 (frames are numbered from 0 without gaps)"},
      {"@0,0,Hips,0,0,0,0,1,0\n0,0,Spine,0,0,0,,,\n1,0.1,Hips,0,0,0,0,1,0\n2,0.2,Hips,0,0,0,0,1,"
       "0\n",
       "t.csv:5: frame 1 has no row for joint 'Spine' unlike frame 0"},
      {"@0,0,Hips,0,0,0,0,1,0\n1,0.1,Hips,0,0,0,0,1,0\n2,0.5,Hips,0,0,0,0,1,0\n",
       "t.csv: frame 1 is at 0.100000 s; the time column must step evenly"},
      {"@0,0,\"Hips,0,0,0,0,1,0\n", "t.csv:2: a quoted field is not closed"},
      {"@-1,0,Hips,0,0,0,0,1,0\n", "t.csv:2: expected a frame number, found '-1'"},
  };
  for (const BadTable& bad : cases) {
    std::string text = bad.text;
    if (!text.empty() && text[0] == '@') text = head + text.substr(1);
    auto result = ParseCsvTable(text, "t.csv", motion.skeleton);
    ASSERT_FALSE(result.ok()) << text;
    EXPECT_EQ(result.status().message().rfind(bad.error, 0), 0u)
        << "got: " << result.status().message() << "\nwanted: " << bad.error;
  }
}

TEST(CsvTable, ImportFindsTheStoredSkeletonByItsJointsOrByAClip) {
  testing::TempDir temp;
  auto library = Library::Open(temp.File("lib.mkb"));
  ASSERT_TRUE(library.ok());
  ImportedMotion motion = SyntheticClip("walk", 10);
  std::string text;
  ASSERT_TRUE(WriteCsvTable(motion.skeleton, motion.clip, {}, text).ok());
  const std::string csv = temp.Write("walk_table.csv", text);

  // No stored skeleton has these joints yet: nothing is stored.
  ImportReport report = ImportMotionFiles(**library, {csv}, {});
  ASSERT_EQ(report.files.size(), 1u);
  EXPECT_FALSE(report.files[0].ok);
  EXPECT_EQ(report.files[0].error,
            csv +
                ": no stored skeleton has the joints this table names ('Hips', ...); import a "
                "clip of that skeleton first");

  auto id = (*library)->PutSkeleton(motion.skeleton);
  ASSERT_TRUE(id.ok());
  motion.clip.skeleton_id = *id;
  ASSERT_TRUE((*library)->PutClip(motion.clip).ok());
  report = ImportMotionFiles(**library, {csv}, {});
  ASSERT_TRUE(report.ok()) << report.files[0].error;
  auto info = (*library)->FindClip("walk_table");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->skeleton_id, *id);
  auto clip = (*library)->ReadClip(info->id);
  ASSERT_TRUE(clip.ok());
  EXPECT_LT(testing::MaxWorldDistanceMm(motion.skeleton, motion.clip, motion.skeleton, *clip), 0.1);

  // A second skeleton with the same joint names makes the choice ambiguous...
  Skeleton other = motion.skeleton;
  other.joints[1].offset.y += 0.05f;
  auto other_id = (*library)->PutSkeleton(other);
  ASSERT_TRUE(other_id.ok());
  const std::string again = temp.Write("walk_again.csv", text);
  report = ImportMotionFiles(**library, {again}, {});
  EXPECT_FALSE(report.ok());
  EXPECT_NE(report.files[0].error.find("2 stored skeletons (#1, #2) have this table's joints; "
                                       "name a clip of the right one (--skeleton CLIP)"),
            std::string::npos)
      << report.files[0].error;
  // ...which naming a clip resolves.
  ImportOptions options;
  options.csv_skeleton = "walk";
  report = ImportMotionFiles(**library, {again}, options);
  EXPECT_TRUE(report.ok()) << report.files[0].error;
}

}  // namespace
}  // namespace motionkb
