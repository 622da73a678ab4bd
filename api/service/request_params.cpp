#include "api/service/request_params.h"

#include <charconv>
#include <cmath>
#include <cstdlib>

#include "base/base64.h"
#include "motion/group_path.h"

namespace motionkb {

std::optional<std::string> Param(const Query& query, const char* name) {
  auto it = query.find(name);
  if (it == query.end()) return std::nullopt;
  return it->second;
}

Problem IntParam(const Query& req, const char* name, int64_t min, int64_t max, int64_t& out) {
  const std::optional<std::string> text = Param(req, name);
  if (!text) return {};
  const std::string_view digits = *text;
  int64_t v = 0;
  auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec != std::errc() || ptr != digits.data() + digits.size()) {
    return BadRequest(
        "query parameter '" + std::string(name) + "': expected an integer, found '" + *text + "'",
        name);
  }
  if (v < min || v > max) {
    return BadRequest("query parameter '" + std::string(name) + "': " + *text +
                          " is out of range [" + std::to_string(min) + ", " + std::to_string(max) +
                          "]",
                      name);
  }
  out = v;
  return {};
}

Problem NumberParam(const Query& req, const char* name, double min, double max, double& out) {
  auto text = Param(req, name);
  if (!text) return {};
  char* end = nullptr;
  const double v = std::strtod(text->c_str(), &end);
  if (text->empty() || end != text->c_str() + text->size() || !std::isfinite(v)) {
    return BadRequest(
        "query parameter '" + std::string(name) + "': expected a number, found '" + *text + "'",
        name);
  }
  if (v < min || v > max) {
    return BadRequest("query parameter '" + std::string(name) + "': " + *text + " is out of range",
                      name);
  }
  out = v;
  return {};
}

Problem BoolParam(const Query& req, const char* name, bool& out) {
  auto text = Param(req, name);
  if (!text) return {};
  if (*text == "true" || *text == "1" || text->empty()) {
    out = true;
  } else if (*text == "false" || *text == "0") {
    out = false;
  } else {
    return BadRequest("query parameter '" + std::string(name) + "': expected true or false", name);
  }
  return {};
}

// tag=key or tag=key=value, repeatable.
Problem TagParams(const Query& req,
                  std::vector<std::pair<std::string, std::optional<std::string>>>& out) {
  auto range = req.equal_range("tag");
  for (auto it = range.first; it != range.second; ++it) {
    const std::string& text = it->second;
    const size_t eq = text.find('=');
    std::string key = text.substr(0, eq);
    if (key.empty()) return BadRequest("query parameter 'tag': '" + text + "' has no key", "tag");
    if (eq == std::string::npos) {
      out.emplace_back(std::move(key), std::nullopt);
    } else {
      out.emplace_back(std::move(key), text.substr(eq + 1));
    }
  }
  return {};
}

// The tag= parameters added to a tag map (a bare key gets the value "").
Problem TagMapParams(const Query& query, std::map<std::string, std::string>& out) {
  std::vector<std::pair<std::string, std::optional<std::string>>> tags;
  if (Problem p = TagParams(query, tags)) return p;
  for (auto& [key, value] : tags) out[key] = value.value_or("");
  return {};
}

// ?group=, normalised into `out`; `out` stays as it is when absent.
Problem GroupParam(const Query& query, std::string& out) {
  auto group = Param(query, "group");
  if (!group) return {};
  auto normalized = NormalizeGroupPath(*group);
  if (!normalized.ok()) {
    return BadRequest("query parameter 'group': " + normalized.status().message(), "group");
  }
  out = std::move(normalized).value();
  return {};
}

// ?limits=report|clamp|reject (default report), as `motionkb import --limits`.
Problem LimitsParam(const Query& query, LimitPolicy& out) {
  auto text = Param(query, "limits");
  if (!text) return {};
  auto policy = ParseLimitPolicy(*text);
  if (!policy.ok()) {
    return BadRequest("query parameter 'limits': " + policy.status().message(), "limits");
  }
  out = *policy;
  return {};
}

Problem MotionParams(const Query& req, BvhImportOptions& bvh) {
  double scale = 0.0;
  if (Problem p = NumberParam(req, "scale", 1e-6, 1e6, scale)) return p;
  bvh.scale = static_cast<float>(scale);
  if (auto up = Param(req, "up")) {
    if (*up != "y" && *up != "z") return BadRequest("query parameter 'up': expected y or z", "up");
    bvh.up = *up == "z" ? UpAxis::kZ : UpAxis::kY;
  }
  return {};
}

std::optional<int64_t> ParseId(std::string_view text) {
  int64_t id = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc() || ptr != text.data() + text.size() || id <= 0) return std::nullopt;
  return id;
}

// The opaque paging cursor: base64url of "after:ID".
std::string EncodeCursor(int64_t after_id) {
  return Base64UrlEncode("after:" + std::to_string(after_id));
}

std::optional<int64_t> DecodeCursor(std::string_view cursor) {
  const std::optional<std::string> decoded = Base64UrlDecode(cursor);
  if (!decoded) return std::nullopt;
  const std::string& text = *decoded;
  if (text.rfind("after:", 0) != 0) return std::nullopt;
  const std::string_view digits = std::string_view(text).substr(6);
  int64_t id = 0;
  auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
  if (ec != std::errc() || ptr != digits.data() + digits.size() || id < 0) return std::nullopt;
  return id;
}

}  // namespace motionkb
