#include "base/json_text.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>

#include "base/utf8.h"

namespace motionkb {

using nlohmann::json;

void AppendFloatText(std::string& out, float value) {
  char buffer[48];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  double back = 0.0;
  std::from_chars(buffer, end, back);
  if (static_cast<float>(back) != value) {
    // Rounding twice (decimal -> double -> float) missed: the double itself is exact.
    end = std::to_chars(buffer, buffer + sizeof buffer, static_cast<double>(value)).ptr;
  }
  out.append(buffer, end);
}

namespace {

// True when `d` is exactly a float32 (so it came from one, or is as precise as one).
bool IsFloat32(double d) {
  return std::fabs(d) <= std::numeric_limits<float>::max() &&
         static_cast<double>(static_cast<float>(d)) == d;
}

void AppendNumber(std::string& out, double d) {
  if (!std::isfinite(d)) {
    out += "null";  // as nlohmann writes them
    return;
  }
  if (IsFloat32(d)) {
    const size_t start = out.size();
    AppendFloatText(out, static_cast<float>(d));
    if (std::string_view(out).substr(start).find_first_of(".e") == std::string_view::npos) {
      out += ".0";  // "30" would read back as an integer
    }
    return;
  }
  char buffer[64];
  char* end = nlohmann::detail::to_chars(buffer, buffer + sizeof buffer, d);
  out.append(buffer, end);
}

// Strings that need no escaping (valid UTF-8, no quote, backslash or control character) are
// copied; the rest go through nlohmann, which escapes them and replaces invalid bytes.
void AppendString(std::string& out, const std::string& text) {
  bool plain = true;
  bool ascii = true;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || c == '"' || c == '\\') {
      plain = false;
      break;
    }
    if (u >= 0x80) ascii = false;
  }
  if (plain && (ascii || !InvalidUtf8Offset(text).has_value())) {
    out += '"';
    out += text;
    out += '"';
    return;
  }
  out += json(text).dump(-1, ' ', /*ensure_ascii=*/false, json::error_handler_t::replace);
}

void Indent(std::string& out, int indent, int depth) {
  out += '\n';
  out.append(static_cast<size_t>(indent) * static_cast<size_t>(depth), ' ');
}

void Append(std::string& out, const json& value, int indent, int depth) {
  switch (value.type()) {
    case json::value_t::object: {
      if (value.empty()) {
        out += "{}";
        return;
      }
      out += '{';
      bool first = true;
      for (auto it = value.begin(); it != value.end(); ++it) {
        if (!first) out += ',';
        first = false;
        if (indent >= 0) Indent(out, indent, depth + 1);
        AppendString(out, it.key());
        out += indent >= 0 ? ": " : ":";
        Append(out, it.value(), indent, depth + 1);
      }
      if (indent >= 0) Indent(out, indent, depth);
      out += '}';
      return;
    }
    case json::value_t::array: {
      if (value.empty()) {
        out += "[]";
        return;
      }
      out += '[';
      bool first = true;
      for (const json& item : value) {
        if (!first) out += ',';
        first = false;
        if (indent >= 0) Indent(out, indent, depth + 1);
        Append(out, item, indent, depth + 1);
      }
      if (indent >= 0) Indent(out, indent, depth);
      out += ']';
      return;
    }
    case json::value_t::string:
      AppendString(out, value.get_ref<const std::string&>());
      return;
    case json::value_t::number_float:
      AppendNumber(out, value.get<double>());
      return;
    case json::value_t::number_integer: {
      char buffer[24];
      auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value.get<int64_t>());
      out.append(buffer, end);
      return;
    }
    case json::value_t::number_unsigned: {
      char buffer[24];
      auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value.get<uint64_t>());
      out.append(buffer, end);
      return;
    }
    default:  // null, booleans, binary, discarded: nlohmann's own text
      out += value.dump(-1, ' ', /*ensure_ascii=*/false, json::error_handler_t::replace);
      return;
  }
}

}  // namespace

std::string JsonText(const json& value, int indent) {
  std::string out;
  Append(out, value, indent, 0);
  return out;
}

}  // namespace motionkb
