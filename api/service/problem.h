#pragma once
// Errors of the HTTP service as RFC 9457 problem details (application/problem+json), and
// strict readers for JSON request bodies whose errors name the field.

#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "base/json_document.h"  // JsonTypeName, for the readers of bodies
#include "base/status.h"

namespace httplib {
struct Response;
}

namespace motionkb {

// What went wrong with a request. status 0 means nothing did.
struct Problem {
  int status = 0;
  std::string detail;  // names the field, line or joint that is wrong
  // Extension members: "field", "line", "joint", "code" and the like.
  nlohmann::json extra = nlohmann::json::object();

  explicit operator bool() const { return status != 0; }
};

// A 400 whose detail names `field` (also given as the "field" member when not empty).
Problem BadRequest(std::string detail, std::string_view field = "");
Problem MakeProblem(int status, std::string detail);
// Maps a Status to its HTTP status: invalid argument 400, not found 404, already exists and
// failed precondition 409, I/O 503, corruption and internal 500. A message that starts with
// "FILE:LINE:" also sets the "line" member.
Problem FromStatus(const Status& status);

// The standard phrase for an HTTP status ("Not Found").
std::string_view StatusTitle(int status);
// Fills `res` with the problem as application/problem+json.
void WriteProblem(httplib::Response& res, const Problem& problem, std::string_view instance);

// Fills `res` with a 500 whose detail and "error_id" carry a new id, and writes one line naming
// the id, `method`, `path` and `what` to standard error. For a handler that threw.
void WriteInternalError(httplib::Response& res, std::string_view what, std::string_view method,
                        std::string_view path);

// --- strict JSON input
// Parses a request body; a syntax error names the byte where it was found.
std::optional<nlohmann::json> ParseJsonBody(std::string_view body, Problem& problem);
// `value` at `path` must be an object with no fields other than `allowed`.
Problem CheckObject(const nlohmann::json& value, std::string_view path,
                    std::initializer_list<std::string_view> allowed);
// A number within [min, max]; `path` names the field in errors.
Problem ReadNumber(const nlohmann::json& value, std::string_view path, double min, double max,
                   double& out);
Problem ReadInteger(const nlohmann::json& value, std::string_view path, int64_t min, int64_t max,
                    int64_t& out);
Problem ReadString(const nlohmann::json& value, std::string_view path, size_t max_length,
                   std::string& out);
// "joints.LeftKnee" + "min_deg" -> "joints.LeftKnee.min_deg".
std::string FieldPath(std::string_view parent, std::string_view child);

}  // namespace motionkb
