#include "db/fact_columns.h"

namespace motionkb {

float FactColumn(const sqlite::Statement& row, int col) {
  return row.ColumnIsNull(col) ? kNoFact : static_cast<float>(row.ColumnDouble(col));
}

MotionFacts ReadFactColumns(const sqlite::Statement& row, int first) {
  MotionFacts facts;
  facts.speed = FactColumn(row, first);
  facts.stride = FactColumn(row, first + 1);
  facts.cadence = FactColumn(row, first + 2);
  facts.turn_rate = FactColumn(row, first + 3);
  facts.travel_heading = FactColumn(row, first + 4);
  facts.travel_direction = FactColumn(row, first + 5);
  facts.vertical_range = FactColumn(row, first + 6);
  return facts;
}

}  // namespace motionkb
