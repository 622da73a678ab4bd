#include "base/float_text.h"

#include <charconv>
#include <cstdint>

namespace motionkb {
namespace {

constexpr float kPowersOfTen[] = {1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f,
                                  1e6f, 1e7f, 1e8f, 1e9f, 1e10f};  // all exact in float
constexpr uint32_t kExactFloatIntegers = 1u << 24;

bool IsDigit(char c) { return static_cast<unsigned>(c - '0') < 10u; }

}  // namespace

const char* ParseFloat(const char* first, const char* last, float* value) {
  const char* p = first;
  if (p < last && *p == '+') {
    ++p;
    if (p < last && *p == '-') return nullptr;  // "+-5" is not a number
  }
  const char* number = p;  // where std::from_chars starts (it reads '-' itself)
  const bool negative = p < last && *p == '-';
  if (negative) ++p;
  uint32_t mantissa = 0;
  int digits = 0;
  int fraction_digits = 0;
  while (p < last && IsDigit(*p)) {
    mantissa = mantissa * 10 + static_cast<uint32_t>(*p - '0');
    ++digits;
    ++p;
  }
  if (p < last && *p == '.') {
    ++p;
    while (p < last && IsDigit(*p)) {
      mantissa = mantissa * 10 + static_cast<uint32_t>(*p - '0');
      ++digits;
      ++fraction_digits;
      ++p;
    }
  }
  const bool exponent = p < last && (*p == 'e' || *p == 'E');
  if (digits > 0 && digits <= 9 && !exponent && mantissa < kExactFloatIntegers &&
      fraction_digits < static_cast<int>(sizeof kPowersOfTen / sizeof kPowersOfTen[0])) {
    const float magnitude = static_cast<float>(mantissa) / kPowersOfTen[fraction_digits];
    *value = negative ? -magnitude : magnitude;
    return p;
  }
  const auto [end, ec] = std::from_chars(number, last, *value);
  return ec == std::errc() ? end : nullptr;
}

}  // namespace motionkb
