#pragma once
// The one reader of the stored motion facts. clip_analysis and clip_segments (migration 3 in
// db/library_schema.cpp, docs/library-format.md) both hold the seven fact columns below, in
// this order; the clip index and Library::GetAnalysis read them through these functions, so
// that a NULL (a fact the analysis could not give) reads back as kNoFact everywhere.

#include <string_view>

#include "db/sqlite.h"
#include "motion/clip_analysis.h"

namespace motionkb {

// The fact columns in the order ReadFactColumns expects them, for a SELECT list.
inline constexpr std::string_view kFactColumns =
    "speed, stride, cadence, turn_rate, travel_heading, travel_direction, vertical_range";

// One stored fact: column `col` of `row`, kNoFact when it is NULL.
float FactColumn(const sqlite::Statement& row, int col);

// The seven facts of kFactColumns from columns first .. first + 6 of `row`.
MotionFacts ReadFactColumns(const sqlite::Statement& row, int first);

}  // namespace motionkb
