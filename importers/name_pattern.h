#pragma once
// File-name patterns that turn names into a group and tags at import.
//
// A pattern is literal text with {field} captures, matched against the whole file stem
// (the name without folders and extension):
//   {group}   the clip's group; several {group} captures join with '/' ("a/b")
//   {name}    the clip's name (default: the whole stem)
//   {_}       matched and ignored
//   {KEY}     any other word: the tag KEY=value
// "{{" and "}}" stand for literal braces. Two captures must be separated by literal text.
// Captures are non-empty and take the shortest text that lets the rest match, so
// "dataset-1_{group}_{style}_{_}" turns "dataset-1_walk-back_tired_001" into group
// "walk-back" and tag style=tired.

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"

namespace motionkb {

struct NameMatch {
  std::string group;                        // "" when the pattern has no {group}
  std::optional<std::string> name;          // set when the pattern has {name}
  std::map<std::string, std::string> tags;  // from {KEY} captures
};

class NamePattern {
 public:
  static Result<NamePattern> Parse(std::string_view pattern);
  // The captures, or nullopt when `stem` does not match.
  std::optional<NameMatch> Match(std::string_view stem) const;
  const std::string& text() const { return text_; }

 private:
  struct Piece {
    bool capture = false;
    std::string text;  // the literal, or the field name of a capture
  };
  bool MatchFrom(size_t piece, std::string_view rest, std::vector<std::string_view>& values) const;

  std::string text_;
  std::vector<Piece> pieces_;
};

}  // namespace motionkb
