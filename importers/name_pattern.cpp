#include "importers/name_pattern.h"

#include <cctype>

namespace motionkb {

Result<NamePattern> NamePattern::Parse(std::string_view pattern) {
  NamePattern out;
  out.text_ = std::string(pattern);
  auto error = [&](const std::string& what) {
    return Status::InvalidArgument("name pattern '" + std::string(pattern) + "': " + what);
  };
  std::string literal;
  for (size_t i = 0; i < pattern.size(); ++i) {
    const char c = pattern[i];
    if (c == '{' && i + 1 < pattern.size() && pattern[i + 1] == '{') {
      literal += '{';
      ++i;
    } else if (c == '}' && i + 1 < pattern.size() && pattern[i + 1] == '}') {
      literal += '}';
      ++i;
    } else if (c == '{') {
      const size_t close = pattern.find('}', i);
      if (close == std::string_view::npos)
        return error("'{' at " + std::to_string(i + 1) + " is not closed");
      std::string field(pattern.substr(i + 1, close - i - 1));
      if (field.empty()) return error("empty field '{}' at " + std::to_string(i + 1));
      for (char f : field) {
        if (!(std::isalnum(static_cast<unsigned char>(f)) || f == '_' || f == '-' || f == '.')) {
          return error("field '{" + field + "}' may only use letters, digits, '_', '-' and '.'");
        }
      }
      if (!literal.empty()) {
        out.pieces_.push_back({false, literal});
        literal.clear();
      } else if (!out.pieces_.empty() && out.pieces_.back().capture) {
        return error("captures '{" + out.pieces_.back().text + "}' and '{" + field +
                     "}' need literal text between them");
      }
      if (field == "name") {
        for (const Piece& p : out.pieces_) {
          if (p.capture && p.text == "name") return error("{name} appears twice");
        }
      }
      out.pieces_.push_back({true, field});
      i = close;
    } else if (c == '}') {
      return error("'}' at " + std::to_string(i + 1) + " has no '{' (write '}}' for a brace)");
    } else {
      literal += c;
    }
  }
  if (!literal.empty()) out.pieces_.push_back({false, literal});
  if (out.pieces_.empty()) return error("empty pattern");
  return out;
}

bool NamePattern::MatchFrom(size_t piece, std::string_view rest,
                            std::vector<std::string_view>& values) const {
  if (piece == pieces_.size()) return rest.empty();
  const Piece& p = pieces_[piece];
  if (!p.capture) {
    if (rest.substr(0, p.text.size()) != p.text) return false;
    return MatchFrom(piece + 1, rest.substr(p.text.size()), values);
  }
  // Shortest first; a capture followed by nothing takes all that is left.
  const size_t min_length = piece + 1 == pieces_.size() ? rest.size() : 1;
  for (size_t length = std::max<size_t>(min_length, 1); length <= rest.size(); ++length) {
    values.push_back(rest.substr(0, length));
    if (MatchFrom(piece + 1, rest.substr(length), values)) return true;
    values.pop_back();
  }
  return false;
}

std::optional<NameMatch> NamePattern::Match(std::string_view stem) const {
  std::vector<std::string_view> values;
  if (!MatchFrom(0, stem, values)) return std::nullopt;
  NameMatch match;
  size_t v = 0;
  for (const Piece& p : pieces_) {
    if (!p.capture) continue;
    const std::string value(values[v++]);
    if (p.text == "group") {
      if (!match.group.empty()) match.group += '/';
      match.group += value;
    } else if (p.text == "name") {
      match.name = value;
    } else if (p.text != "_") {
      match.tags[p.text] = value;
    }
  }
  return match;
}

}  // namespace motionkb
