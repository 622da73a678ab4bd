#pragma once
// Reading JSON documents a person wrote (JSON clips, scenes): the parse with the line and
// column of a syntax error, and the field paths and type names that messages use, so that
// every document reader says where it is wrong the same way ("label:3:14: JSON syntax error:
// ...", "label: characters[1].path[0].to: expected ...").

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"

namespace motionkb {

// A JSON path built lazily: a chain of keys and indices on the stack, made into text only
// when an error names it ("keys.joints.LeftLeg.keys[3].t").
struct JsonPath {
  const JsonPath* parent = nullptr;
  std::string_view key;  // a field name, or "" with index >= 0
  int index = -1;

  JsonPath Field(std::string_view name) const { return {this, name, -1}; }
  JsonPath At(size_t i) const { return {this, {}, static_cast<int>(i)}; }

  // Fields joined by '.', indices in brackets, a field that is not plain text (letters,
  // digits, _ - :) as a quoted JSON string in brackets.
  std::string Text() const;
};

// "null", "a boolean", "a string", "an array", "an object", "a number": what was found.
std::string JsonTypeName(const nlohmann::json& value);

// "a, b or c", for the fields a message expects.
std::string JoinNames(const std::vector<std::string_view>& names);

// The shortest decimal that reads back as `value` ("0.1", "1e-07", "30"), for messages.
std::string NumberText(double value);

// Field checks of one document; every error is kInvalidArgument "label: path: what" (no path
// part for the document itself). Readers of a format derive from it and add their own.
class JsonFieldReader {
 public:
  explicit JsonFieldReader(std::string label) : label_(std::move(label)) {}

  Status Error(const JsonPath& path, const std::string& what) const;
  // "expected EXPECTED, found a string".
  Status Expected(const JsonPath& path, const char* expected, const nlohmann::json& found) const;

  // `value` is an object with only `allowed` fields and every `required` one.
  Status CheckObject(const nlohmann::json& value, const JsonPath& path,
                     const std::vector<std::string_view>& allowed,
                     const std::vector<std::string_view>& required) const;

  Status GetString(const nlohmann::json& value, const JsonPath& path, std::string* out) const;
  // A finite number.
  Status GetDouble(const nlohmann::json& value, const JsonPath& path, double* out) const;
  // A finite number above 0.
  Status GetPositive(const nlohmann::json& value, const JsonPath& path, double* out) const;

  const std::string& label() const { return label_; }
  // The path of the last error made, "" for the document itself: for a caller that reports
  // the field apart from the message (a service's problem).
  const std::string& error_field() const { return error_field_; }

 private:
  std::string label_;
  mutable std::string error_field_;
};

// The document, or kInvalidArgument "label:line:column: JSON syntax error: ..." (1-based line
// and column of the byte the parser failed at), or "label: JSON number error: ..." for a number
// beyond double's range, which nlohmann reports without a position.
Result<nlohmann::json> ParseJsonDocument(std::string_view text, const std::string& label);

}  // namespace motionkb
