// FormatFixed: the one "%.*f" formatter the messages of query/ share.
#include "base/format.h"

#include <gtest/gtest.h>

#include <limits>

namespace motionkb {
namespace {

TEST(FormatFixedTest, WritesExactlyTheAskedDecimals) {
  EXPECT_EQ(FormatFixed(1.5, 2), "1.50");
  EXPECT_EQ(FormatFixed(18.6, 1), "18.6");
  EXPECT_EQ(FormatFixed(0.12345, 3), "0.123");
  EXPECT_EQ(FormatFixed(2.0, 0), "2");
}

TEST(FormatFixedTest, RoundsAndKeepsTheSign) {
  EXPECT_EQ(FormatFixed(4.56, 1), "4.6");
  EXPECT_EQ(FormatFixed(-0.25, 1), "-0.2");  // binary 0.25 is exact: round half to even
  EXPECT_EQ(FormatFixed(-0.04, 1), "-0.0");
}

TEST(FormatFixedTest, LargeAndNonFiniteValuesAreWrittenWhole) {
  EXPECT_EQ(FormatFixed(1e30, 2), "1000000000000000019884624838656.00");
  EXPECT_EQ(FormatFixed(std::numeric_limits<double>::infinity(), 2), "inf");
}

}  // namespace
}  // namespace motionkb
