// JsonText: nlohmann's text byte for byte, except that numbers which are exactly a float32 are
// written as the shortest decimal that reads back as that float.

#include "base/json_text.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

namespace motionkb {
namespace {

using nlohmann::json;

std::string Nlohmann(const json& value, int indent) {
  return value.dump(indent, ' ', /*ensure_ascii=*/false, json::error_handler_t::replace);
}

TEST(JsonText, FloatsAreWrittenAsTheShortestTextOfTheFloat) {
  // What a stored float32 fact became in --json before: its double's 17 digits.
  EXPECT_EQ(Nlohmann(json(static_cast<double>(107.142857f)), -1), "107.14286041259766");
  EXPECT_EQ(JsonText(json(static_cast<double>(107.142857f))), "107.14286");
  EXPECT_EQ(JsonText(json(static_cast<double>(0.1f))), "0.1");
  EXPECT_EQ(JsonText(json(static_cast<double>(1.3f))), "1.3");
  EXPECT_EQ(JsonText(json(static_cast<double>(1e-7f))), "1e-07");
  // Whole numbers stay floating-point on reading back; zeros keep their sign.
  EXPECT_EQ(JsonText(json(30.0)), "30.0");
  EXPECT_EQ(JsonText(json(0.0)), "0.0");
  EXPECT_EQ(JsonText(json(-0.0)), "-0.0");
  EXPECT_EQ(JsonText(json(std::nan(""))), "null");
  EXPECT_EQ(JsonText(json(-std::numeric_limits<double>::infinity())), "null");
  // A double that is no float keeps every digit it needs.
  EXPECT_EQ(JsonText(json(1.0 / 3.0)), "0.3333333333333333");
  EXPECT_EQ(JsonText(json(1.3)), "1.3");
  EXPECT_EQ(JsonText(json(1e300)), Nlohmann(json(1e300), -1));
  // Integers are integers.
  EXPECT_EQ(JsonText(json(int64_t{-12})), "-12");
  EXPECT_EQ(JsonText(json(uint64_t{18446744073709551615u})), "18446744073709551615");
}

TEST(JsonText, EveryFloatReadsBackBitExact) {
  std::mt19937 random(11);
  std::uniform_int_distribution<uint32_t> bits;
  int checked = 0;
  for (int i = 0; i < 200'000; ++i) {
    const float value = std::bit_cast<float>(bits(random));
    if (!std::isfinite(value)) continue;
    const std::string text = JsonText(json(static_cast<double>(value)));
    const auto back = static_cast<float>(json::parse(text).get<double>());
    ASSERT_EQ(std::bit_cast<uint32_t>(back), std::bit_cast<uint32_t>(value)) << text;
    ++checked;
  }
  EXPECT_GT(checked, 190'000);
}

TEST(JsonText, EverythingButFloatsIsWhatNlohmannWrites) {
  const json value = {
      {"empty_object", json::object()},
      {"empty_array", json::array()},
      {"nested", {{"a", {1, 2, {{"b", nullptr}}}}, {"t", true}, {"f", false}}},
      {"escapes", "quote \" backslash \\ tab \t newline \n bell \x07"},
      {"unicode", "café 歩く"},
      {"invalid", std::string("caf\xE9 \xFF")},
      {std::string("key \"\xC3"), "x"},
      {"numbers", {0, -1, 1.0 / 3.0, 2.5, 1e20}},
  };
  for (int indent : {-1, 0, 2, 4}) {
    EXPECT_EQ(JsonText(value, indent), Nlohmann(value, indent)) << "indent " << indent;
  }
}

}  // namespace
}  // namespace motionkb
