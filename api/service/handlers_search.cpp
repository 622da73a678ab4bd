// POST /v1/search: clips or gait cycles by type, tags, gait and facts (query/search.h).

#include <memory>

#include "api/service/request_bodies.h"
#include "api/service/request_params.h"
#include "api/service/responses.h"
#include "api/service/server_internal.h"
#include "app/json_views.h"
#include "base/angles.h"
#include "motion/clip_analysis.h"
#include "motion/group_path.h"
#include "query/search.h"

namespace motionkb {

using nlohmann::json;

namespace {

// One fact of a search request: {"min", "max"} filter (an arc for angles), {"target",
// "weight"} ranking, or both. Angles come in degrees.
Problem ReadFactQuery(const json& body, const char* key, Fact fact, bool angle,
                      SearchQuery& query) {
  if (!body.contains(key)) return {};
  const json& v = body[key];
  if (Problem p = CheckObject(v, key, {"min", "max", "target", "weight"})) return p;
  const double limit = angle ? 3600.0 : 1e9;
  auto read = [&](const char* name, double& out) -> Problem {
    double value = 0.0;
    if (Problem p = ReadNumber(v[name], FieldPath(key, name), -limit, limit, value)) return p;
    out = angle ? Radians(value) : value;
    return {};
  };
  if (v.contains("min") || v.contains("max")) {
    FactRange range;
    if (v.contains("min")) {
      if (Problem p = read("min", range.lo)) return p;
    }
    if (v.contains("max")) {
      if (Problem p = read("max", range.hi)) return p;
    }
    if (!angle && range.lo > range.hi) {
      return BadRequest("field '" + std::string(key) + "': min is greater than max", key);
    }
    query.ranges[static_cast<int>(fact)] = range;
  }
  if (v.contains("target")) {
    FactTarget target;
    target.fact = fact;
    if (Problem p = read("target", target.value)) return p;
    if (v.contains("weight")) {
      if (Problem p = ReadNumber(v["weight"], FieldPath(key, "weight"), 0.0, 1e6, target.weight)) {
        return p;
      }
    }
    query.targets.push_back(target);
  } else if (v.contains("weight")) {
    return BadRequest("field '" + FieldPath(key, "weight") + "' needs a target",
                      FieldPath(key, "weight"));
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

// The fields of a search body (docs/search.md) into `query`: types, tags, gaits, the facts
// (filters and targets), text, level and a limit of at most `max_limit`.
Problem ReadSearchQuery(const json& body, int64_t max_limit, SearchQuery& query) {
  if (Problem p = ReadStrings(
          body, "types", 1024, "an array of group paths",
          [&](const std::string& text, const std::string& field) -> Problem {
            auto normalized = NormalizeGroupPath(text);
            if (!normalized.ok()) {
              return BadRequest("field '" + field + "': " + normalized.status().message(), field);
            }
            query.types.push_back(std::move(normalized).value());
            return {};
          })) {
    return p;
  }
  if (Problem p = ReadTags(body, "tags", query.with_tags)) return p;
  if (Problem p = ReadTags(body, "without_tags", query.without_tags)) return p;
  if (Problem p = ReadStrings(body, "gaits", 64, "an array of gait names",
                              [&](const std::string& text, const std::string& field) -> Problem {
                                auto gait = ParseGaitClass(text);
                                if (!gait.ok()) {
                                  return BadRequest(
                                      "field '" + field + "': " + gait.status().message(), field);
                                }
                                query.gaits.push_back(*gait);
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
    if (Problem p = ReadFactQuery(body, f.query, f.fact, f.angle, query)) return p;
  }
  if (body.contains("text")) {
    if (Problem p = ReadString(body["text"], "text", 1024, query.text)) return p;
  }
  if (body.contains("level")) {
    std::string level;
    if (Problem p = ReadString(body["level"], "level", 16, level)) return p;
    if (level == "clips") {
      query.level = SearchLevel::kClips;
    } else if (level == "segments") {
      query.level = SearchLevel::kSegments;
    } else if (level == "all") {
      query.level = SearchLevel::kAll;
    } else {
      return BadRequest("field 'level': expected clips, segments or all, found '" + level + "'",
                        "level");
    }
  }
  if (body.contains("limit")) {
    int64_t limit = 0;
    if (Problem p = ReadInteger(body["limit"], "limit", 1, max_limit, limit)) {
      return p;
    }
    query.limit = static_cast<int>(limit);
  }
  return {};
}

}  // namespace

Problem Service::Impl::SearchClips(Call& call) {
  Problem problem;
  auto body = ParseJsonBody(call.body, problem);
  if (!body) return problem;
  if (Problem p = CheckObject(*body, "",
                              {"types", "tags", "without_tags", "gaits", "speed", "stride",
                               "cadence", "turn_rate_deg", "travel_heading_deg", "heading_deg",
                               "travel_direction_deg", "duration", "text", "level", "limit"})) {
    return p;
  }
  SearchQuery query;
  if (Problem p = ReadSearchQuery(*body, options_.limits.max_page_size, query)) return p;
  if (Status s = ValidateQuery(query); !s.ok()) return FromStatus(s);
  const std::shared_ptr<const ClipIndex> index = Index();
  Result<SearchResult> result = Status::Internal("not searched");
  if (query.text.empty()) {
    result = Search(*index, query);  // the index alone: no library read
  } else {
    Snapshot snapshot;
    if (Problem p = ReadSnapshot(snapshot)) return p;
    result = Search(*snapshot, *index, query);
  }
  if (!result.ok()) return FromStatus(result.status());
  json out = SearchResultJson(*result);  // as `motionkb query search --json` prints it
  for (json& hit : out["hits"]) {
    hit["links"] = {{"clip", "/v1/clips/" + std::to_string(hit["clip_id"].get<int64_t>())}};
  }
  SendJson(call.res, out);
  return {};
}

}  // namespace motionkb
