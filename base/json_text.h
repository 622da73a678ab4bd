#pragma once
// JSON as text for output: the CLI's --json, the service's bodies and problems, the files the
// writers make. One way to write it, so that no output can throw and every number reads the
// same everywhere:
// - a string that is not valid UTF-8 (the library never stores one, but a file path or a
//   request line can hold one) is written with U+FFFD in place of its invalid bytes instead of
//   raising nlohmann's type_error;
// - a floating-point number whose value is exactly a float32 (everything the library stores and
//   computes in float: facts, frames, offsets) is written as the shortest decimal that reads
//   back (as a double, then rounded to float, as every reader here does) as that float:
//   `107.14286`, not the double's `107.14286041259766`. Other doubles are written as nlohmann
//   writes them (the shortest decimal that reads back as the double). Whole numbers keep a
//   ".0" so that they read back as floating-point; NaN and infinities are written as null.
// Otherwise the text is what nlohmann's dump(indent) writes, byte for byte.

#include <nlohmann/json.hpp>
#include <string>

namespace motionkb {

// `indent` < 0: one line; else pretty-printed with that many spaces.
std::string JsonText(const nlohmann::json& value, int indent = -1);

// Appends the shortest decimal that reads back (parsed as a double, then rounded to float) as
// `value`, as std::to_chars writes it ("0.1", "1e-07", "-0", "30"): for writers that format
// their own JSON (importers/json_clip.cpp). `value` must be finite.
void AppendFloatText(std::string& out, float value);

}  // namespace motionkb
