// POST /v1/search: clips or gait cycles by type, tags, gait and facts. This reads the body
// into app/search_library.h's settings; the query, the search and the answer are the use case's
// (as for `motionkb query search`).

#include <memory>
#include <optional>

#include "api/service/request_bodies.h"
#include "api/service/request_params.h"
#include "api/service/responses.h"
#include "api/service/server_internal.h"
#include "app/search_library.h"
#include "motion/clip_analysis.h"
#include "motion/group_path.h"
#include "query/search.h"

namespace motionkb {

using nlohmann::json;

namespace {

// One fact of a search request: {"min", "max"} filter (an arc for angles), {"target",
// "weight"} ranking, or both, in the answer's units (degrees for angles: app/search_library.h
// turns them into the index's).
Problem ReadFactQuery(const json& body, const char* key, bool angle, FactSettings& setting) {
  if (!body.contains(key)) return {};
  const json& v = body[key];
  if (Problem p = CheckObject(v, key, {"min", "max", "target", "weight"})) return p;
  const double limit = angle ? 3600.0 : 1e9;
  auto read = [&](const char* name, std::optional<double>& out) -> Problem {
    if (!v.contains(name)) return {};
    double value = 0.0;
    if (Problem p = ReadNumber(v[name], FieldPath(key, name), -limit, limit, value)) return p;
    out = value;
    return {};
  };
  if (Problem p = read("min", setting.min)) return p;
  if (Problem p = read("max", setting.max)) return p;
  if (!angle && setting.min && setting.max && *setting.min > *setting.max) {
    return BadRequest("field '" + std::string(key) + "': min is greater than max", key);
  }
  if (Problem p = read("target", setting.target)) return p;
  if (v.contains("weight")) {
    if (!setting.target) {
      return BadRequest("field '" + FieldPath(key, "weight") + "' needs a target",
                        FieldPath(key, "weight"));
    }
    if (Problem p = ReadNumber(v["weight"], FieldPath(key, "weight"), 0.0, 1e6, setting.weight)) {
      return p;
    }
  }
  return {};
}

// The facts a search names: its request field, which fact, and whether it is an angle
// (degrees outside, radians inside). A hit's facts are FactsJson's (app/json_views.h).
struct FactField {
  const char* query;
  Fact fact;
  bool angle;
};
constexpr FactField kFactFields[] = {
    {"speed", Fact::kSpeed, false},
    {"stride", Fact::kStride, false},
    {"cadence", Fact::kCadence, false},
    {"turn_rate_deg", Fact::kTurnRate, true},
    {"travel_heading_deg", Fact::kTravelHeading, true},
    {"heading_deg", Fact::kTravelHeading, true},  // travel_heading_deg's older spelling
    {"travel_direction_deg", Fact::kTravelDirection, true},
    {"duration", Fact::kDuration, false},
};

// The fields of a search body (docs/search.md) into `settings`, the one reader of the request:
// types, tags, gaits, the facts (filters and targets, kFactFields), text, level and a limit of
// at most `max_limit`; any other field is a 400 naming it.
Problem ReadSearchSettings(const json& body, int64_t max_limit, SearchSettings& settings) {
  // (A fact's field in kFactFields is listed here too.)
  if (Problem p = CheckObject(body, "",
                              {"types", "tags", "without_tags", "gaits", "speed", "stride",
                               "cadence", "turn_rate_deg", "travel_heading_deg", "heading_deg",
                               "travel_direction_deg", "duration", "text", "level", "limit"})) {
    return p;
  }
  if (Problem p = ReadStrings(
          body, "types", 1024, "an array of group paths",
          [&](const std::string& text, const std::string& field) -> Problem {
            auto normalized = NormalizeGroupPath(text);
            if (!normalized.ok()) {
              return BadRequest("field '" + field + "': " + normalized.status().message(), field);
            }
            settings.types.push_back(std::move(normalized).value());
            return {};
          })) {
    return p;
  }
  if (Problem p = ReadTags(body, "tags", settings.with_tags)) return p;
  if (Problem p = ReadTags(body, "without_tags", settings.without_tags)) return p;
  if (Problem p = ReadStrings(body, "gaits", 64, "an array of gait names",
                              [&](const std::string& text, const std::string& field) -> Problem {
                                auto gait = ParseGaitClass(text);
                                if (!gait.ok()) {
                                  return BadRequest(
                                      "field '" + field + "': " + gait.status().message(), field);
                                }
                                settings.gaits.push_back(*gait);
                                return {};
                              })) {
    return p;
  }
  // One fact, one field: the name and its alias together would query it twice.
  if (body.contains("travel_heading_deg") && body.contains("heading_deg")) {
    return BadRequest(
        "fields 'travel_heading_deg' and 'heading_deg' are one fact (heading_deg is its older "
        "spelling): give one",
        "heading_deg");
  }
  for (const FactField& f : kFactFields) {
    FactSettings& setting = settings.facts[static_cast<size_t>(f.fact)];
    if (Problem p = ReadFactQuery(body, f.query, f.angle, setting)) return p;
  }
  if (body.contains("text")) {
    if (Problem p = ReadString(body["text"], "text", 1024, settings.text)) return p;
  }
  if (body.contains("level")) {
    std::string level;
    if (Problem p = ReadString(body["level"], "level", 16, level)) return p;
    const std::optional<SearchLevel> parsed = SearchLevelFromName(level);
    if (!parsed) {
      return BadRequest("field 'level': expected clips, segments or all, found '" + level + "'",
                        "level");
    }
    settings.level = *parsed;
  }
  if (body.contains("limit")) {
    int64_t limit = 0;
    if (Problem p = ReadInteger(body["limit"], "limit", 1, max_limit, limit)) return p;
    settings.limit = static_cast<int>(limit);
  }
  return {};
}

}  // namespace

Problem Service::Impl::SearchClips(Call& call) {
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  SearchSettings settings;
  if (Problem p = ReadSearchSettings(*body, options_.limits.max_page_size, settings)) return p;
  auto query = BuildSearchQuery(settings);
  if (!query.ok()) return FromStatus(query.status());
  const std::shared_ptr<const ClipIndex> index = Index();
  Snapshot snapshot;  // read only for a query with text: the index alone answers the others
  if (!query->text.empty()) {
    if (Problem p = ReadSnapshot(snapshot)) return p;
  }
  auto answer = SearchLibrary(query->text.empty() ? nullptr : &*snapshot, *index, *query);
  if (!answer.ok()) return FromStatus(answer.status());
  json out = SearchAnswerJson(*answer);  // as `motionkb query search --json` prints it
  for (json& hit : out["hits"]) {
    hit["links"] = {{"clip", "/v1/clips/" + std::to_string(hit["clip_id"].get<int64_t>())}};
  }
  SendJson(call.res, out);
  return {};
}

}  // namespace motionkb
