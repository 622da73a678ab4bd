// ParseFloat must give std::from_chars's exact bits on every input, fast path or not.

#include "base/float_text.h"

#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cstdint>
#include <random>
#include <string>

namespace motionkb {
namespace {

void ExpectSameAsFromChars(const std::string& text) {
  float ours = -1.0f, reference = -2.0f;
  const char* end = ParseFloat(text.data(), text.data() + text.size(), &ours);
  const char* begin = text.data() + (text.front() == '+' ? 1 : 0);
  const auto [ref_end, ec] = std::from_chars(begin, text.data() + text.size(), reference);
  if (ec != std::errc()) {
    EXPECT_EQ(end, nullptr) << text;
    return;
  }
  ASSERT_NE(end, nullptr) << text;
  EXPECT_EQ(end, ref_end) << text;
  EXPECT_EQ(std::bit_cast<uint32_t>(ours), std::bit_cast<uint32_t>(reference)) << text;
}

TEST(FloatText, HandPickedCasesMatchFromChars) {
  for (const char* text : {"0",
                           "-0",
                           "+0",
                           "1",
                           "-1",
                           "93.523",
                           "-0.53398",
                           "0.0333333",
                           "16777215",
                           "16777216",
                           "16777217",
                           "123456789",
                           "1234567890",
                           "0.1",
                           "0.000001",
                           "0.0000000001",
                           "0.00000000001",
                           "1.87007e-05",
                           "2.5E+01",
                           "-1.5e3",
                           "1.",
                           ".5",
                           "-.5",
                           "00012.500",
                           "3.4028235e38",
                           "1e39",
                           "nan",
                           "inf",
                           "-",
                           "+",
                           ".",
                           "abc",
                           "1.2.3",
                           "-0.0"}) {
    ExpectSameAsFromChars(text);
  }
}

TEST(FloatText, RandomDecimalsMatchFromCharsBitForBit) {
  std::mt19937_64 random(20261213);
  for (int i = 0; i < 200000; ++i) {
    const int int_digits = static_cast<int>(random() % 7);
    const int frac_digits = static_cast<int>(random() % 9);
    std::string text = random() % 2 ? "-" : "";
    for (int d = 0; d < int_digits; ++d) text += static_cast<char>('0' + random() % 10);
    if (int_digits == 0) text += '0';
    if (frac_digits > 0) {
      text += '.';
      for (int d = 0; d < frac_digits; ++d) text += static_cast<char>('0' + random() % 10);
    }
    ExpectSameAsFromChars(text);
  }
}

TEST(FloatText, StopsAtTheFirstCharacterThatIsNotPartOfTheNumber) {
  const std::string text = "12.5 7";
  float value = 0.0f;
  const char* end = ParseFloat(text.data(), text.data() + text.size(), &value);
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end - text.data(), 4);
  EXPECT_EQ(value, 12.5f);
}

}  // namespace
}  // namespace motionkb
