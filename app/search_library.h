#pragma once
// Searching the library, written once for `motionkb query search` and POST /v1/search (issue
// 13). Each shell reads its own spelling of a search (the CLI's flags, the service's JSON body
// fields, docs/search.md) into SearchSettings, and this builds the query and runs it; the
// answer is app/json_views.h SearchResultJson for both, with the index's entry count.
//
// The shells differ where they must: the CLI loads the index for one search and prints its
// timings; the service keeps its index loaded and adds a link to each hit's clip.

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "query/search.h"

namespace motionkb {

// One fact's part of a search, in the answer's units (degrees, and degrees per second, for
// the turn rate, headings and directions; docs/search.md): a ranking target with its weight,
// and/or a filter from min to max (either end open; for a heading or direction both ends are
// needed: the arc from min counter-clockwise to max).
struct FactSettings {
  std::optional<double> target;
  double weight = 1.0;
  std::optional<double> min, max;
};

// A search as both shells take it (SearchQuery in the answer's units, types as typed).
struct SearchSettings {
  std::vector<std::string> types;  // group paths; normalised here
  std::vector<TagFilter> with_tags, without_tags;
  std::vector<GaitClass> gaits;
  std::array<FactSettings, kFactCount> facts;  // indexed by Fact
  std::string text;
  SearchLevel level = SearchLevel::kClips;
  int limit = 10;
};

// Whether a fact is given in degrees (radians in the index): the turn rate, the headings and
// directions.
bool FactInDegrees(Fact fact);

// "clips", "segments" or "all"; nullopt for another word (each shell names its setting).
std::optional<SearchLevel> SearchLevelFromName(std::string_view name);

// The query the settings ask for, units turned into the index's; kInvalidArgument as
// query/search.h ValidateQuery says (a type that is no group path names the type).
Result<SearchQuery> BuildSearchQuery(const SearchSettings& settings);

// What a search found, and in how many index entries it looked.
struct SearchAnswer {
  SearchResult result;
  size_t entries = 0;
  // Every type the query names is one no group has: nothing can match (a typo, a group named
  // otherwise; result.unknown_types says which groups come nearest). The CLI exits 1 then.
  bool no_type_known = false;
};

// Runs `query` over `index`, resolving its text (when it has any) with `library`'s full-text
// index; `library` may be null for a query without text (the service then reads no library).
Result<SearchAnswer> SearchLibrary(Library* library, const ClipIndex& index,
                                   const SearchQuery& query);

// The answer both shells give: SearchResultJson (matched, hits, unknown_types) and entries.
nlohmann::json SearchAnswerJson(const SearchAnswer& answer);

}  // namespace motionkb
