#include "query/search.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "base/angles.h"
#include "motion/group_path.h"

namespace motionkb {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

// a - b wrapped to [-pi, pi].
double AngleDelta(double a, double b) { return std::remainder(a - b, kTwoPi); }
// a wrapped to [0, 2pi).
double Turn(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}

struct ActiveRange {
  int fact;
  bool angle;
  double lo, hi;  // linear bounds, or for angles lo and the arc's width in hi
};

struct ActiveTarget {
  int fact;
  bool angle;
  double value;
  double scale;  // weight / spread^2
};

// A candidate hit: what ranking and tie-breaking need.
struct Candidate {
  double score2;
  int32_t clip;  // ordinal: name order
  uint8_t kind;
  int32_t first;
  uint32_t entry;
};

// Best first: lower score, then clip name, clips before segments, earlier frames.
bool Better(const Candidate& a, const Candidate& b) {
  if (a.score2 != b.score2) return a.score2 < b.score2;
  if (a.clip != b.clip) return a.clip < b.clip;
  if (a.kind != b.kind) return a.kind < b.kind;
  return a.first < b.first;
}

std::string FactLabel(int f) { return FactName(static_cast<Fact>(f)); }

}  // namespace

bool GroupHasType(std::string_view path, std::string_view type) {
  if (type.empty()) return true;
  for (size_t pos = path.find(type); pos != std::string_view::npos;
       pos = path.find(type, pos + 1)) {
    const size_t end = pos + type.size();
    if ((pos == 0 || path[pos - 1] == '/') && (end == path.size() || path[end] == '/')) {
      return true;
    }
  }
  return false;
}

namespace {

// Levenshtein distance over bytes.
size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::vector<std::string_view> Segments(std::string_view path) {
  std::vector<std::string_view> out;
  while (!path.empty()) {
    const size_t slash = std::min(path.find('/'), path.size());
    out.push_back(path.substr(0, slash));
    path.remove_prefix(std::min(slash + 1, path.size()));
  }
  return out;
}

}  // namespace

std::vector<std::string> NearestGroups(const ClipIndex& index, std::string_view type,
                                       size_t count) {
  std::set<std::string> paths;  // the groups of clips and their ancestors
  for (int g = 0; g < index.group_count(); ++g) {
    std::string_view path = index.group_path(g);
    while (!path.empty() && paths.insert(std::string(path)).second) {
      const size_t slash = path.rfind('/');
      path = slash == std::string_view::npos ? std::string_view() : path.substr(0, slash);
    }
  }
  const size_t type_segments = std::max<size_t>(1, Segments(type).size());
  std::vector<std::pair<size_t, std::string>> ranked;
  for (const std::string& path : paths) {
    const std::vector<std::string_view> segments = Segments(path);
    const size_t run = std::min(type_segments, segments.size());
    size_t best = std::string::npos;
    for (size_t first = 0; first + run <= segments.size(); ++first) {
      // The run as it is written in the path: segments first .. first + run - 1.
      const char* begin = segments[first].data();
      const char* end = segments[first + run - 1].data() + segments[first + run - 1].size();
      best = std::min(best, EditDistance(type, std::string_view(begin, end - begin)));
    }
    ranked.emplace_back(best, path);
  }
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    if (a.second.size() != b.second.size()) return a.second.size() < b.second.size();
    return a.second < b.second;
  });
  std::vector<std::string> out;
  for (size_t i = 0; i < ranked.size() && i < count; ++i) out.push_back(ranked[i].second);
  return out;
}

Status ValidateQuery(const SearchQuery& q) {
  for (const std::string& type : q.types) {
    auto normalized = NormalizeGroupPath(type);
    if (!normalized.ok()) {
      return Status::InvalidArgument("type '" + type + "': " + normalized.status().message());
    }
  }
  for (const auto* list : {&q.with_tags, &q.without_tags}) {
    for (const TagFilter& tag : *list) {
      if (tag.key.empty()) return Status::InvalidArgument("a tag filter has no key");
    }
  }
  for (int f = 0; f < kFactCount; ++f) {
    if (!q.ranges[f]) continue;
    const FactRange& r = *q.ranges[f];
    if (std::isnan(r.lo) || std::isnan(r.hi)) {
      return Status::InvalidArgument(FactLabel(f) + " range has a bound that is not a number");
    }
    if (FactIsAngle(static_cast<Fact>(f))) {
      if (!std::isfinite(r.lo) || !std::isfinite(r.hi)) {
        return Status::InvalidArgument(FactLabel(f) +
                                       " range needs both ends (an arc from one angle to another)");
      }
    } else if (r.lo > r.hi) {
      return Status::InvalidArgument(FactLabel(f) + " range " + std::to_string(r.lo) + ".." +
                                     std::to_string(r.hi) +
                                     " is empty (its low end is above its high end)");
    }
  }
  for (const FactTarget& t : q.targets) {
    if (!std::isfinite(t.value)) {
      return Status::InvalidArgument("the " + std::string(FactName(t.fact)) +
                                     " target is not a finite number");
    }
    if (!std::isfinite(t.weight) || t.weight < 0.0) {
      return Status::InvalidArgument("the " + std::string(FactName(t.fact)) +
                                     " weight must be a number >= 0");
    }
  }
  if (q.limit < 1) {
    return Status::InvalidArgument("limit must be at least 1 (got " + std::to_string(q.limit) +
                                   ")");
  }
  return Status::Ok();
}

namespace {

// The groups of the wanted types (every group when the query names none); a type no group has
// goes to `unknown_types` with the groups nearest to it.
std::vector<uint8_t> WantedGroups(const ClipIndex& index, const SearchQuery& q,
                                  std::vector<UnknownType>& unknown_types) {
  const int groups = index.group_count();
  std::vector<uint8_t> group_ok(groups, q.types.empty() ? 1 : 0);
  if (q.types.empty()) return group_ok;
  std::vector<std::string> types;
  for (const std::string& type : q.types) types.push_back(*NormalizeGroupPath(type));
  for (const std::string& type : types) {
    bool known = false;
    for (int g = 0; g < groups; ++g) {
      if (GroupHasType(index.group_path(g), type)) {
        group_ok[g] = 1;
        known = true;
      }
    }
    if (!known) unknown_types.push_back({type, NearestGroups(index, type)});
  }
  return group_ok;
}

// The clips (by ordinal) that pass the tag and text filters into `clip_ok`, left empty when the
// query has none of them (every clip passes). False when a wanted tag is on no clip, so no
// clip can pass.
bool PassingClips(const ClipIndex& index, const SearchQuery& q, std::span<const int64_t> text_clips,
                  std::vector<uint8_t>& clip_ok) {
  const int clips = index.clip_count();
  if (q.with_tags.empty() && q.without_tags.empty() && q.text.empty()) return true;
  clip_ok.assign(clips, 0);
  if (q.with_tags.empty()) {
    std::fill(clip_ok.begin(), clip_ok.end(), 1);
  } else {
    std::vector<int> tags;
    for (const TagFilter& t : q.with_tags) {
      const int tag = index.FindTag(t.key, t.value);
      if (tag < 0) return false;  // no clip has it
      tags.push_back(tag);
    }
    // Count memberships; a clip passes when it is in every list.
    std::vector<uint16_t> count(clips, 0);
    for (int tag : tags) {
      for (int32_t c : index.TagClips(tag)) ++count[c];
    }
    for (int c = 0; c < clips; ++c) clip_ok[c] = count[c] == tags.size() ? 1 : 0;
  }
  for (const TagFilter& t : q.without_tags) {
    const int tag = index.FindTag(t.key, t.value);
    if (tag < 0) continue;
    for (int32_t c : index.TagClips(tag)) clip_ok[c] = 0;
  }
  if (!q.text.empty()) {
    std::vector<uint8_t> text_ok(clips, 0);
    for (int64_t id : text_clips) {
      const int c = index.ClipOrdinal(id);
      if (c >= 0) text_ok[c] = 1;
    }
    for (int c = 0; c < clips; ++c) clip_ok[c] &= text_ok[c];
  }
  return true;
}

// The per-entry filters and ranking of a query, compiled against the index's columns. The
// speed range is kept apart: within a group entries are ordered by speed, so it narrows the
// group's range of entries instead of being tested per entry.
struct EntryTest {
  bool gait_ok[kGaitClassCount];
  std::optional<FactRange> speed_range;
  std::vector<ActiveRange> ranges;
  std::vector<ActiveTarget> targets;
  std::array<const float*, kFactCount> column{};
  const int32_t* entry_clip = nullptr;
  const uint8_t* entry_gait = nullptr;
};

EntryTest CompileEntryTest(const ClipIndex& index, const SearchQuery& q) {
  EntryTest test;
  for (int g = 0; g < kGaitClassCount; ++g) test.gait_ok[g] = q.gaits.empty();
  for (GaitClass g : q.gaits) test.gait_ok[static_cast<int>(g)] = true;

  const int speed = static_cast<int>(Fact::kSpeed);
  test.speed_range = q.ranges[speed];
  for (int f = 0; f < kFactCount; ++f) {
    if (!q.ranges[f] || f == speed) continue;
    const FactRange& r = *q.ranges[f];
    if (FactIsAngle(static_cast<Fact>(f))) {
      const double width = r.hi - r.lo >= kTwoPi ? kTwoPi : Turn(r.hi - r.lo);
      test.ranges.push_back({f, true, r.lo, width});
    } else {
      test.ranges.push_back({f, false, r.lo, r.hi});
    }
  }
  for (const FactTarget& t : q.targets) {
    const int f = static_cast<int>(t.fact);
    const double spread = index.spread(t.fact);
    test.targets.push_back({f, FactIsAngle(t.fact), t.value, t.weight / (spread * spread)});
  }
  for (int f = 0; f < kFactCount; ++f) {
    test.column[f] = index.column(static_cast<Fact>(f)).data();
  }
  test.entry_clip = index.clip_column().data();
  test.entry_gait = index.gait_column().data();
  return test;
}

// Entry i's squared score when it passes the gait, range and target tests (a target fact not
// measured fails it); nullopt when it does not.
std::optional<double> EntryScore2(const EntryTest& test, size_t i) {
  if (!test.gait_ok[test.entry_gait[i]]) return std::nullopt;
  for (const ActiveRange& r : test.ranges) {
    const double x = test.column[r.fact][i];
    const bool pass = r.angle ? !std::isnan(x) && Turn(x - r.lo) <= r.hi + 1e-9
                              : x >= r.lo && x <= r.hi;  // false for NaN
    if (!pass) return std::nullopt;
  }
  double score2 = 0.0;
  for (const ActiveTarget& t : test.targets) {
    const double x = test.column[t.fact][i];
    if (std::isnan(x)) return std::nullopt;
    const double d = t.angle ? AngleDelta(x, t.value) : x - t.value;
    score2 += t.scale * d * d;
  }
  return score2;
}

// The best `limit` candidates seen, kept as a max-heap under Better (the worst kept on top).
class BestHits {
 public:
  explicit BestHits(size_t limit) : limit_(limit) { best_.reserve(limit + 1); }

  void Consider(const Candidate& c) {
    if (best_.size() < limit_) {
      best_.push_back(c);
      std::push_heap(best_.begin(), best_.end(), Better);
    } else if (Better(c, best_.front())) {
      std::pop_heap(best_.begin(), best_.end(), Better);
      best_.back() = c;
      std::push_heap(best_.begin(), best_.end(), Better);
    }
  }

  // The kept candidates, best first.
  std::vector<Candidate> Sorted() && {
    std::sort(best_.begin(), best_.end(), Better);
    return std::move(best_);
  }

 private:
  size_t limit_;
  std::vector<Candidate> best_;
};

// Group g's entries of `kind`, narrowed to the query's speed range when it has one.
std::pair<size_t, size_t> GroupEntries(const ClipIndex& index, const EntryTest& test,
                                       EntryKind kind, int g) {
  auto [begin, end] = index.GroupRange(kind, g);
  if (begin == end || !test.speed_range) return {begin, end};
  // Within a group entries are ordered by speed, missing speeds last.
  const float* speeds = test.column[static_cast<int>(Fact::kSpeed)];
  const double lo = test.speed_range->lo, hi = test.speed_range->hi;
  begin = static_cast<size_t>(
      std::partition_point(speeds + begin, speeds + end, [&](float x) { return x < lo; }) - speeds);
  end =
      static_cast<size_t>(std::partition_point(speeds + begin, speeds + end,
                                               [&](float x) { return x <= hi && !std::isnan(x); }) -
                          speeds);
  return {begin, end};
}

SearchHit MakeHit(const ClipIndex& index, const EntryTest& test, const Candidate& c) {
  SearchHit hit;
  const size_t i = c.entry;
  hit.kind = index.kind(i);
  hit.clip_id = index.clip_id(c.clip);
  hit.clip_name = index.clip_name(c.clip);
  hit.group = index.group_path(index.clip_group(c.clip));
  hit.segment = index.segment_index(i);
  hit.first_frame = index.first_frame(i);
  hit.last_frame = index.last_frame(i);
  hit.gait = index.gait(i);
  for (int f = 0; f < kFactCount; ++f) hit.facts[f] = test.column[f][i];
  hit.score = std::sqrt(c.score2);
  return hit;
}

}  // namespace

Result<SearchResult> Search(const ClipIndex& index, const SearchQuery& q,
                            std::span<const int64_t> text_clips) {
  MOTIONKB_RETURN_IF_ERROR(ValidateQuery(q));
  SearchResult result;
  const std::vector<uint8_t> group_ok = WantedGroups(index, q, result.unknown_types);
  std::vector<uint8_t> clip_ok;  // empty: every clip
  if (!PassingClips(index, q, text_clips, clip_ok)) return result;
  const EntryTest test = CompileEntryTest(index, q);

  BestHits best(static_cast<size_t>(q.limit));
  for (EntryKind kind : {EntryKind::kClip, EntryKind::kSegment}) {
    if (q.level == SearchLevel::kClips && kind != EntryKind::kClip) continue;
    if (q.level == SearchLevel::kSegments && kind != EntryKind::kSegment) continue;
    for (int g = 0; g < index.group_count(); ++g) {
      if (!group_ok[g]) continue;
      const auto [begin, end] = GroupEntries(index, test, kind, g);
      for (size_t i = begin; i < end; ++i) {
        const int32_t c = test.entry_clip[i];
        if (!clip_ok.empty() && !clip_ok[c]) continue;
        const std::optional<double> score2 = EntryScore2(test, i);
        if (!score2) continue;
        ++result.matched;
        best.Consider({*score2, c, static_cast<uint8_t>(kind), index.first_frame(i),
                       static_cast<uint32_t>(i)});
      }
    }
  }

  const std::vector<Candidate> kept = std::move(best).Sorted();
  result.hits.reserve(kept.size());
  for (const Candidate& c : kept) result.hits.push_back(MakeHit(index, test, c));
  return result;
}

Result<SearchResult> Search(Library& library, const ClipIndex& index, const SearchQuery& query) {
  if (query.text.empty()) return Search(index, query);
  auto ids = library.MatchClipText(query.text);
  if (!ids.ok()) return ids.status();
  return Search(index, query, *ids);
}

}  // namespace motionkb
