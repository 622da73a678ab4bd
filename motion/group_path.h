#pragma once
// Group paths name nodes of the motion-group hierarchy: "locomotion/walk/back".
// "" is the top level. Segments are non-empty, have no '/', no control characters and are
// not "." or "..".

#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"

namespace motionkb {

// Trims surrounding '/' and white space and checks every segment; "a//b" is an error.
Result<std::string> NormalizeGroupPath(std::string_view path);
// "a/b/c" -> {"a", "a/b", "a/b/c"}; "" -> {}.
std::vector<std::string> GroupPathPrefixes(std::string_view normalized_path);
// The parent path of "a/b/c" is "a/b"; of "a" it is "".
std::string_view GroupParent(std::string_view normalized_path);
// True when `path` is `ancestor` or lies below it ("" is everyone's ancestor).
bool GroupIsWithin(std::string_view path, std::string_view ancestor);

}  // namespace motionkb
