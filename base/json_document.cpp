#include "base/json_document.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <utility>

#include "base/json_text.h"

namespace motionkb {
namespace {

using nlohmann::json;

// 1-based line and column of byte `offset` of `text`.
std::pair<size_t, size_t> LineColumn(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  size_t line = 1;
  size_t line_start = 0;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return {line, offset - line_start + 1};
}

}  // namespace

std::string JsonPath::Text() const {
  std::vector<const JsonPath*> chain;
  for (const JsonPath* p = this; p != nullptr; p = p->parent) chain.push_back(p);
  std::string out;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const JsonPath& p = **it;
    if (p.index >= 0) {
      out += '[' + std::to_string(p.index) + ']';
    } else if (!p.key.empty()) {
      const bool plain = std::all_of(p.key.begin(), p.key.end(), [](unsigned char c) {
        return std::isalnum(c) != 0 || c == '_' || c == '-' || c == ':';
      });
      if (plain) {
        if (!out.empty()) out += '.';
        out += p.key;
      } else {
        out += "[" + JsonText(json(std::string(p.key))) + "]";
      }
    }
  }
  return out;
}

std::string JsonTypeName(const json& value) {
  switch (value.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::string:
      return "a string";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "a number";
    default:
      return "something else";
  }
}

std::string JoinNames(const std::vector<std::string_view>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i];
  }
  return out;
}

std::string NumberText(double value) {
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

Status JsonFieldReader::Error(const JsonPath& path, const std::string& what) const {
  const std::string where = path.Text();
  error_field_ = where;
  return Status::InvalidArgument(label_ + ": " + (where.empty() ? "" : where + ": ") + what);
}

Status JsonFieldReader::Expected(const JsonPath& path, const char* expected,
                                 const json& found) const {
  return Error(path, std::string("expected ") + expected + ", found " + JsonTypeName(found));
}

Status JsonFieldReader::CheckObject(const json& value, const JsonPath& path,
                                    const std::vector<std::string_view>& allowed,
                                    const std::vector<std::string_view>& required) const {
  if (!value.is_object()) return Expected(path, "an object", value);
  for (const auto& item : value.items()) {
    if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
      return Error(path.Field(item.key()), "unknown field (expected " + JoinNames(allowed) + ")");
    }
  }
  for (std::string_view name : required) {
    if (!value.contains(name)) return Error(path.Field(name), "missing (it is required)");
  }
  return Status::Ok();
}

Status JsonFieldReader::GetString(const json& value, const JsonPath& path, std::string* out) const {
  if (!value.is_string()) return Expected(path, "a string", value);
  *out = value.get<std::string>();
  return Status::Ok();
}

Status JsonFieldReader::GetDouble(const json& value, const JsonPath& path, double* out) const {
  if (!value.is_number()) return Expected(path, "a number", value);
  *out = value.get<double>();
  if (!std::isfinite(*out)) return Error(path, "expected a finite number");
  return Status::Ok();
}

Status JsonFieldReader::GetPositive(const json& value, const JsonPath& path, double* out) const {
  MOTIONKB_RETURN_IF_ERROR(GetDouble(value, path, out));
  if (!(*out > 0.0)) return Error(path, "expected a number above 0, found " + NumberText(*out));
  return Status::Ok();
}

Result<json> ParseJsonDocument(std::string_view text, const std::string& label) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // e.byte is 1-based: the byte the parser had read when it failed.
    const size_t offset = e.byte > 0 ? e.byte - 1 : 0;
    const auto [line, column] = LineColumn(text, offset);
    std::string reason = e.what();
    const size_t cut = reason.find(": ", reason.find("column"));
    if (reason.find("column") != std::string::npos && cut != std::string::npos) {
      reason = reason.substr(cut + 2);
    }
    return Status::InvalidArgument(label + ":" + std::to_string(line) + ":" +
                                   std::to_string(column) + ": JSON syntax error: " + reason);
  } catch (const json::exception& e) {
    // out_of_range 406, a number beyond double's range ("fps": 1e309): no position is given.
    std::string reason = e.what();
    const size_t bracket = reason.find("] ");
    if (bracket != std::string::npos) reason = reason.substr(bracket + 2);
    return Status::InvalidArgument(label + ": JSON number error: " + reason);
  }
}

}  // namespace motionkb
