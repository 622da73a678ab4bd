#pragma once
// How a caller names a request's setting in its messages: the use cases check settings by
// their own names (half_life, hold_seconds) and spell them as the caller's user knows them,
// "--half-life" on the command line, "field 'half_life'" in the service's answers.

#include <functional>
#include <string>
#include <string_view>

namespace motionkb {

// "half_life" -> the caller's spelling of it.
using SettingSpelling = std::function<std::string(std::string_view setting)>;

// The command line's: "half_life" -> "--half-life" (underscores become dashes), but the flags
// not named after their settings: "hold_seconds" -> "--hold", "max_sources" -> "--sources",
// "types" -> "--type". An item of a list setting is its flag ("types[1]" -> "--type": the
// command line repeats the flag, it does not number it).
std::string FlagSpelling(std::string_view setting);

// The service's: "half_life" -> "field 'half_life'".
std::string FieldSpelling(std::string_view setting);

}  // namespace motionkb
