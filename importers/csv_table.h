#pragma once
// Joint-angle tables: reading a clip from CSV (the format is in docs/csv.md), and the vocabulary
// exporters/csv_writer.h writes the same tables with.
//
// Long layout (the default), one row per joint per frame, joints in skeleton order:
//   frame,time,joint,rz_deg,rx_deg,ry_deg,tx_m,ty_m,tz_m
// Wide layout, one row per frame:
//   frame,time,Hips.tx_m,Hips.ty_m,Hips.tz_m,Hips.rz_deg,Hips.rx_deg,Hips.ry_deg,Spine.rz_deg,...
// The rotation columns are listed in the Euler order of the rotation, R = R(first) * R(second)
// * R(third) (the BVH rule), so the header alone says the order; angles are degrees of the
// joint's rotation local to its parent. tx_m..tz_m: the root's position in the world, in
// metres; for other joints their local translation when the clip animates it, else empty
// (long) or absent (wide). time is frame / fps in seconds.

#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "base/work_limits.h"
#include "importers/imported_motion.h"
#include "motion/clip.h"
#include "motion/euler.h"
#include "motion/skeleton.h"

namespace motionkb {

enum class CsvLayout { kLong, kWide };

// The name of the `i`th rotation column (0..2) of `order`: "rz_deg" for i = 0 of ZXY.
std::string CsvRotationColumn(EulerOrder order, int i);

struct CsvImportOptions {
  double fps = 0.0;  // 0: from the time column (30 for a one-frame table)
  int64_t max_rows = 100'000'000;
  WorkLimits limits;  // the frame rate the time column gives, frames x joints
};

// The joint names a table animates, in the order first seen; `label` prefixes errors. Lets a
// caller find the stored skeleton the table belongs to.
Result<std::vector<std::string>> CsvJointNames(std::string_view text, std::string_view label);

// Parses a table of `skeleton`'s joints. Joints the table does not list keep the rest pose.
// The clip is named after the file stem of `label` and carries its name and content hash.
Result<ImportedMotion> ParseCsvTable(std::string_view text, std::string_view label,
                                     const Skeleton& skeleton,
                                     const CsvImportOptions& options = {});

}  // namespace motionkb
