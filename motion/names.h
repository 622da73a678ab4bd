#pragma once
// The character set of the names people give things in the library (docs/library-format.md,
// "Names"). Checked by the store on every write, so every entry point (import, the service,
// the CLI) obeys the same rule and names the field it refused.
//
// A clip name is 1 to kMaxNameBytes bytes of valid UTF-8 with no control characters, no '/'
// or '\' (a name becomes a file name on export), not "." or "..", and not starting with '#'
// (which names clips by id). Group path segments follow the same rule ('#' allowed).

#include <cstddef>
#include <string>
#include <string_view>

#include "base/status.h"

namespace motionkb {

inline constexpr size_t kMaxNameBytes = 200;
// Tag keys and values, descriptions: bytes at most.
inline constexpr size_t kMaxTagBytes = 1000;
inline constexpr size_t kMaxDescriptionBytes = 64 * 1024;

Status CheckClipName(std::string_view name);
// A skeleton name follows the clip name's rule (it is shown and referred to the same way, and
// "#12" names skeleton 12).
Status CheckSkeletonName(std::string_view name);
// One segment of a group path ("walk" in "locomotion/walk").
Status CheckGroupSegment(std::string_view segment, std::string_view path);
// A tag key has no '=', white space or control characters; a value no control characters.
Status CheckTag(std::string_view key, std::string_view value);
// Free text (a description): valid UTF-8, no control characters but tab and newline.
Status CheckDescription(std::string_view text, std::string_view what);

// A file stem made from a clip name that is safe to join to an output folder: what
// CheckClipName allows, with anything else (from an older library) and '"' replaced by '_';
// never empty, never "." or "..", never a path, never a leading '.'.
std::string SafeFileStem(std::string_view name);

}  // namespace motionkb
