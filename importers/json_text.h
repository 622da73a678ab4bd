#pragma once
// JSON as text for output: the CLI's --json, the service's bodies and problems, the files the
// writers make. One way to write it, so that no output can throw: a string that is not valid
// UTF-8 (the library never stores one, but a file path or a request line can hold one) is
// written with U+FFFD in place of its invalid bytes instead of raising nlohmann's type_error.

#include <nlohmann/json.hpp>
#include <string>

namespace motionkb {

// `indent` < 0: one line; else pretty-printed with that many spaces.
std::string JsonText(const nlohmann::json& value, int indent = -1);

}  // namespace motionkb
