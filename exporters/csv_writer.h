#pragma once
// Writes a clip as a joint-angle table (docs/csv.md), the layouts importers/csv_table.h reads.

#include <string>

#include "base/status.h"
#include "importers/csv_table.h"
#include "motion/clip.h"
#include "motion/euler.h"
#include "motion/skeleton.h"

namespace motionkb {

struct CsvExportOptions {
  EulerOrder order = EulerOrder::kZXY;
  CsvLayout layout = CsvLayout::kLong;
};

// The table of `clip`'s frames: angles in `options.order` as degrees, every float the shortest
// text that reads back as it (no "-0"); time is frame / fps.
Status WriteCsvTable(const Skeleton& skeleton, const Clip& clip, const CsvExportOptions& options,
                     std::string& out);

}  // namespace motionkb
