#pragma once
// Clip search: filters and ranking over the in-memory ClipIndex (db/clip_index.h), with free
// text through the library's FTS5 table. docs/search.md specifies the filters and the ranking
// formula. A search reads the index only, so many threads may search one index at once.

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/status.h"
#include "db/clip_index.h"
#include "db/library.h"

namespace motionkb {

// An inclusive range of a fact. For angles (FactIsAngle) it is the arc from lo turning
// counter-clockwise (increasing angle) to hi, so 135deg..-135deg is the 90deg arc through 180deg.
struct FactRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
};

// Rank by closeness to `value`; `weight` >= 0 scales this fact's share of the distance.
struct FactTarget {
  Fact fact = Fact::kSpeed;
  double value = 0.0;
  double weight = 1.0;
};

// A tag a clip must (or must not) carry: the key with any value when `value` is nullopt.
struct TagFilter {
  std::string key;
  std::optional<std::string> value;
};

enum class SearchLevel { kClips, kSegments, kAll };

struct SearchQuery {
  // Motion types as group paths: a type matches the groups whose path holds its segments as
  // consecutive whole segments ("walk" matches "walk", "walk/slow" and "bandai/walk", not
  // "walk-back"), so a type takes in its group's descendants. Empty: every group.
  std::vector<std::string> types;
  std::vector<TagFilter> with_tags;                         // all must be present
  std::vector<TagFilter> without_tags;                      // none may be present
  std::vector<GaitClass> gaits;                             // any of these; empty: any
  std::array<std::optional<FactRange>, kFactCount> ranges;  // indexed by Fact
  std::vector<FactTarget> targets;                          // ranking; none: every match scores 0
  std::string text;  // words in the clip's name or description (FTS5)
  SearchLevel level = SearchLevel::kClips;
  int limit = 10;  // at most this many hits, >= 1
};

struct SearchHit {
  EntryKind kind = EntryKind::kClip;
  int64_t clip_id = 0;
  std::string clip_name;
  std::string group;
  int segment = -1;  // the gait cycle's number within the clip; -1 for a clip
  int first_frame = 0, last_frame = 0;
  GaitClass gait = GaitClass::kUnknown;
  std::array<float, kFactCount> facts{};  // NaN where not measured
  double score = 0.0;                     // 0 is a perfect match; lower is better
};

// A type of the query that no group of the index has (so it can match nothing), with the
// groups nearest to it by spelling, for the hint "no group is of type 'wlak'; nearest: ...".
struct UnknownType {
  std::string type;                  // as normalized
  std::vector<std::string> nearest;  // NearestGroups: closest first, at most 3
};

struct SearchResult {
  std::vector<SearchHit> hits;             // best first
  size_t matched = 0;                      // entries that passed every filter
  std::vector<UnknownType> unknown_types;  // in the order of the query's types
};

// kInvalidArgument naming the field when the query is malformed: a type that is not a group
// path, an empty range (lo > hi for a linear fact), a non-finite bound or target, a negative
// weight, a tag without a key, a limit below 1.
Status ValidateQuery(const SearchQuery& query);

// Searches the index. `text_clips` are the ids of the clips that match query.text (from
// Library::MatchClipText); when the query has text only those can match.
Result<SearchResult> Search(const ClipIndex& index, const SearchQuery& query,
                            std::span<const int64_t> text_clips = {});

// The same, resolving query.text with the library's full-text index.
Result<SearchResult> Search(Library& library, const ClipIndex& index, const SearchQuery& query);

// True when a clip in group `path` is of motion type `type` (both normalized), as above.
bool GroupHasType(std::string_view path, std::string_view type);

// The index's groups (and their ancestors) nearest to `type` by spelling, closest first, at
// most `count`: the edit distance between the type and the best run of as many consecutive
// segments of the group's path, so "walk-bak" finds "bandai/walk-back"; ties go to the shorter
// path, then by name. Empty only when the index has no group but the top level.
std::vector<std::string> NearestGroups(const ClipIndex& index, std::string_view type,
                                       size_t count = 3);

}  // namespace motionkb
