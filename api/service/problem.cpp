#include "api/service/problem.h"

#include <httplib.h>
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "base/json_text.h"
#include "base/utf8.h"

namespace motionkb {

using nlohmann::json;

Problem MakeProblem(int status, std::string detail) {
  Problem p;
  p.status = status;
  p.detail = std::move(detail);
  return p;
}

Problem BadRequest(std::string detail, std::string_view field) {
  Problem p = MakeProblem(400, std::move(detail));
  if (!field.empty()) p.extra["field"] = std::string(field);
  return p;
}

Problem FromStatus(const Status& status) {
  int http = 500;
  switch (status.code()) {
    case StatusCode::kOk:
      return {};
    case StatusCode::kInvalidArgument:
      http = 400;
      break;
    case StatusCode::kNotFound:
      http = 404;
      break;
    case StatusCode::kAlreadyExists:
    case StatusCode::kFailedPrecondition:
      http = 409;
      break;
    case StatusCode::kIoError:
      http = 503;
      break;
    case StatusCode::kCorruption:
    case StatusCode::kInternal:
      http = 500;
      break;
  }
  Problem p = MakeProblem(http, status.message());
  p.extra["code"] = StatusCodeName(status.code());
  // "label:12: expected ..." names a line of the uploaded file.
  const std::string& m = status.message();
  const size_t colon = m.find(':');
  if (colon != std::string::npos && colon + 1 < m.size()) {
    int line = 0;
    const char* begin = m.data() + colon + 1;
    const char* end = m.data() + m.size();
    auto [ptr, ec] = std::from_chars(begin, end, line);
    if (ec == std::errc() && ptr != begin && ptr < end && *ptr == ':' && line > 0) {
      p.extra["line"] = line;
    }
  }
  return p;
}

std::string_view StatusTitle(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 201:
      return "Created";
    case 204:
      return "No Content";
    case 304:
      return "Not Modified";
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 409:
      return "Conflict";
    case 411:
      return "Length Required";
    case 412:
      return "Precondition Failed";
    case 413:
      return "Content Too Large";
    case 414:
      return "URI Too Long";
    case 415:
      return "Unsupported Media Type";
    case 416:
      return "Range Not Satisfiable";
    case 422:
      return "Unprocessable Content";
    case 428:
      return "Precondition Required";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    default:
      return status >= 500 ? "Server Error" : "Client Error";
  }
}

void WriteProblem(httplib::Response& res, const Problem& problem, std::string_view instance) {
  json body = problem.extra.is_object() ? problem.extra : json::object();
  body["type"] = "about:blank";
  body["status"] = problem.status;
  body["title"] = std::string(StatusTitle(problem.status));
  body["detail"] = problem.detail;
  if (!instance.empty()) body["instance"] = std::string(instance);
  res.status = problem.status;
  res.set_content(JsonText(body), "application/problem+json");
}

void WriteInternalError(httplib::Response& res, std::string_view what, std::string_view method,
                        std::string_view path) {
  static std::atomic<uint64_t> next{1};
  char id[32];
  std::snprintf(id, sizeof id, "E%llu-%lx", static_cast<unsigned long long>(next++),
                static_cast<unsigned long>(::getpid()));
  // One line on standard error, the id first so that an operator finds it from the answer.
  std::fprintf(stderr, "motionkb: internal error %s on %s %s: %s\n", id,
               QuoteForMessage(method).c_str(), QuoteForMessage(path).c_str(),
               QuoteForMessage(what).c_str());
  std::fflush(stderr);
  Problem problem = MakeProblem(500, std::string("internal error ") + id +
                                         " (the service log names it): " + QuoteForMessage(what));
  problem.extra["error_id"] = id;
  res.body.clear();
  WriteProblem(res, problem, QuoteForMessage(path));
}

std::optional<json> ParseJsonBody(std::string_view body, Problem& problem) {
  if (body.empty()) {
    problem = BadRequest("the request body is empty; expected a JSON object");
    return std::nullopt;
  }
  try {
    return json::parse(body);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 5: ..." -> after "]".
    const size_t bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    problem = BadRequest("malformed JSON (byte " + std::to_string(e.byte) + "): " + what);
    problem.extra["byte"] = e.byte;
    return std::nullopt;
  } catch (const json::exception& e) {
    // out_of_range 406: a number beyond double's range ("1e309").
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    problem = BadRequest("malformed JSON: " + what);
    return std::nullopt;
  }
}

std::string FieldPath(std::string_view parent, std::string_view child) {
  if (parent.empty()) return std::string(child);
  if (!child.empty() && child.front() == '[') return std::string(parent) + std::string(child);
  return std::string(parent) + "." + std::string(child);
}

Problem CheckObject(const json& value, std::string_view path,
                    std::initializer_list<std::string_view> allowed) {
  const std::string where = path.empty() ? "the request body" : "field '" + std::string(path) + "'";
  if (!value.is_object()) {
    return BadRequest(where + ": expected an object, found " + JsonTypeName(value), path);
  }
  for (const auto& [key, member] : value.items()) {
    bool known = false;
    for (std::string_view name : allowed) known = known || key == name;
    if (!known) {
      std::string names;
      for (std::string_view name : allowed)
        names += (names.empty() ? "" : ", ") + std::string(name);
      const std::string field = FieldPath(path, key);
      return BadRequest("unknown field '" + field + "' (known: " + names + ")", field);
    }
  }
  return {};
}

Problem ReadNumber(const json& value, std::string_view path, double min, double max, double& out) {
  if (!value.is_number()) {
    return BadRequest(
        "field '" + std::string(path) + "': expected a number, found " + JsonTypeName(value), path);
  }
  const double v = value.get<double>();
  if (!std::isfinite(v) || v < min || v > max) {
    return BadRequest("field '" + std::string(path) + "': " + JsonText(value) +
                          " is out of range [" + JsonText(json(min)) + ", " + JsonText(json(max)) +
                          "]",
                      path);
  }
  out = v;
  return {};
}

Problem ReadInteger(const json& value, std::string_view path, int64_t min, int64_t max,
                    int64_t& out) {
  if (!value.is_number_integer()) {
    return BadRequest("field '" + std::string(path) + "': expected an integer, found " +
                          (value.is_number() ? JsonText(value) : JsonTypeName(value)),
                      path);
  }
  if (value.is_number_unsigned() && value.get<uint64_t>() > static_cast<uint64_t>(max)) {
    return BadRequest("field '" + std::string(path) + "': " + JsonText(value) + " is out of range",
                      path);
  }
  const int64_t v = value.get<int64_t>();
  if (v < min || v > max) {
    return BadRequest("field '" + std::string(path) + "': " + std::to_string(v) +
                          " is out of range [" + std::to_string(min) + ", " + std::to_string(max) +
                          "]",
                      path);
  }
  out = v;
  return {};
}

Problem ReadString(const json& value, std::string_view path, size_t max_length, std::string& out) {
  if (!value.is_string()) {
    return BadRequest(
        "field '" + std::string(path) + "': expected a string, found " + JsonTypeName(value), path);
  }
  const auto& s = value.get_ref<const std::string&>();
  if (s.size() > max_length) {
    return BadRequest(
        "field '" + std::string(path) + "' is longer than " + std::to_string(max_length) + " bytes",
        path);
  }
  out = s;
  return {};
}

}  // namespace motionkb
