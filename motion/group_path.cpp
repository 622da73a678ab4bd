#include "motion/group_path.h"

#include "motion/names.h"

namespace motionkb {

Result<std::string> NormalizeGroupPath(std::string_view path) {
  auto trimmable = [](char c) { return c == '/' || c == ' ' || c == '\t'; };
  while (!path.empty() && trimmable(path.front())) path.remove_prefix(1);
  while (!path.empty() && trimmable(path.back())) path.remove_suffix(1);
  size_t start = 0;
  while (start <= path.size() && !path.empty()) {
    size_t end = path.find('/', start);
    if (end == std::string_view::npos) end = path.size();
    std::string_view segment = path.substr(start, end - start);
    if (segment == "." || segment == "..") {
      return Status::InvalidArgument("group path '" + std::string(path) + "' has a '" +
                                     std::string(segment) + "' segment");
    }
    MOTIONKB_RETURN_IF_ERROR(CheckGroupSegment(segment, path));
    start = end + 1;
    if (end == path.size()) break;
  }
  return std::string(path);
}

std::vector<std::string> GroupPathPrefixes(std::string_view normalized_path) {
  std::vector<std::string> prefixes;
  if (normalized_path.empty()) return prefixes;
  for (size_t i = 0; i < normalized_path.size(); ++i) {
    if (normalized_path[i] == '/') prefixes.emplace_back(normalized_path.substr(0, i));
  }
  prefixes.emplace_back(normalized_path);
  return prefixes;
}

std::string_view GroupParent(std::string_view normalized_path) {
  const size_t slash = normalized_path.rfind('/');
  return slash == std::string_view::npos ? std::string_view() : normalized_path.substr(0, slash);
}

bool GroupIsWithin(std::string_view path, std::string_view ancestor) {
  if (ancestor.empty()) return true;
  if (path.size() < ancestor.size() || path.substr(0, ancestor.size()) != ancestor) return false;
  return path.size() == ancestor.size() || path[ancestor.size()] == '/';
}

}  // namespace motionkb
