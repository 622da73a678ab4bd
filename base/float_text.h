#pragma once
// Reading float32 values from text, as fast as the plain decimals of motion files allow.

namespace motionkb {

// Parses one number at [first, last) like std::from_chars(first, last, *value) (plus an
// optional leading '+'), with the same bit-exact result. Returns the end of the number, or
// nullptr when there is none or it does not fit a float. Plain decimals with at most nine
// digits, whose digits fit a float exactly, take Clinger's fast path: one exact integer
// divided by an exact power of ten is correctly rounded by IEEE division. Everything else
// (exponents, long mantissas, inf, nan) goes to std::from_chars.
const char* ParseFloat(const char* first, const char* last, float* value);

}  // namespace motionkb
