#pragma once
// The query parameters of a request, read strictly: each reader leaves `out` as it is when the
// parameter is absent and answers a 400 naming the parameter when it is malformed.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "api/service/problem.h"
#include "app/library_import.h"
#include "importers/bvh_reader.h"

namespace motionkb {

// The query parameters, decoded (as Service::Impl::Call::query holds them).
using Query = std::multimap<std::string, std::string>;

// The query parameter, or nullopt when absent.
std::optional<std::string> Param(const Query& query, const char* name);

// An integer in [min, max].
Problem IntParam(const Query& req, const char* name, int64_t min, int64_t max, int64_t& out);
// A finite number in [min, max].
Problem NumberParam(const Query& req, const char* name, double min, double max, double& out);
// true, 1 or no value; false or 0.
Problem BoolParam(const Query& req, const char* name, bool& out);

// tag=key or tag=key=value, repeatable.
Problem TagParams(const Query& req,
                  std::vector<std::pair<std::string, std::optional<std::string>>>& out);
// The tag= parameters added to a tag map (a bare key gets the value "").
Problem TagMapParams(const Query& query, std::map<std::string, std::string>& out);

// ?group=, normalised into `out`; `out` stays as it is when absent.
Problem GroupParam(const Query& query, std::string& out);

// ?limits=report|clamp|reject (default report), as `motionkb import --limits`.
Problem LimitsParam(const Query& query, LimitPolicy& out);

// ?scale= and ?up= of a BVH upload.
Problem MotionParams(const Query& req, BvhImportOptions& bvh);

// A record id in a path ("12"): a positive integer, nullopt otherwise.
std::optional<int64_t> ParseId(std::string_view text);

// The opaque paging cursor: base64url of "after:ID".
std::string EncodeCursor(int64_t after_id);
// The id a cursor EncodeCursor made names; nullopt for any other text.
std::optional<int64_t> DecodeCursor(std::string_view cursor);

}  // namespace motionkb
