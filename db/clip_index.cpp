#include "db/clip_index.h"

#include <algorithm>
#include <cmath>

#include "base/angles.h"
#include "db/fact_columns.h"
#include "db/library.h"

namespace motionkb {
namespace {

constexpr float kDegF = static_cast<float>(kDeg);  // the spread floors are float

// The smallest spread ranking divides by, per fact (see docs/search.md).
constexpr std::array<float, kFactCount> kSpreadFloor = {
    0.05f,         // speed, m/s
    0.05f,         // stride, m
    2.0f,          // cadence, steps/min
    1.0f * kDegF,  // turn rate, rad/s
    5.0f * kDegF,  // travel heading
    5.0f * kDegF,  // travel direction
    0.1f,          // duration, s
};

float Spread(std::span<const float> values, bool angle, float floor) {
  double n = 0.0, a = 0.0, b = 0.0;
  for (float v : values) {
    if (!std::isfinite(v)) continue;
    n += 1.0;
    if (angle) {
      a += std::cos(v);
      b += std::sin(v);
    } else {
      a += v;
      b += static_cast<double>(v) * v;
    }
  }
  if (n < 2.0) return floor;
  double spread;
  if (angle) {
    const double r = std::clamp(std::hypot(a, b) / n, 1e-9, 1.0);
    spread = std::min(std::sqrt(-2.0 * std::log(r)), kPi);
  } else {
    const double mean = a / n;
    spread = std::sqrt(std::max(0.0, b / n - mean * mean));
  }
  return std::max(static_cast<float>(spread), floor);
}

void SetFacts(std::array<float, kFactCount>& out, const MotionFacts& f, double duration) {
  out = {f.speed,
         f.stride,
         f.cadence,
         f.turn_rate,
         f.travel_heading,
         f.travel_direction,
         static_cast<float>(duration)};
}

GaitClass GaitOrUnknown(const std::string& text) {
  auto gait = ParseGaitClass(text);
  return gait.ok() ? *gait : GaitClass::kUnknown;
}

}  // namespace

const char* FactName(Fact fact) {
  switch (fact) {
    case Fact::kSpeed:
      return "speed";
    case Fact::kStride:
      return "stride";
    case Fact::kCadence:
      return "cadence";
    case Fact::kTurnRate:
      return "turn_rate";
    case Fact::kTravelHeading:
      return "travel_heading";
    case Fact::kTravelDirection:
      return "travel_direction";
    case Fact::kDuration:
      return "duration";
  }
  return "?";
}

bool FactIsAngle(Fact fact) {
  return fact == Fact::kTravelHeading || fact == Fact::kTravelDirection;
}

int ClipIndex::ClipOrdinal(int64_t id) const {
  auto it = ordinal_of_id_.find(id);
  return it == ordinal_of_id_.end() ? -1 : it->second;
}

int ClipIndex::FindTag(std::string_view key, const std::optional<std::string>& value) const {
  std::string text(key);
  if (value) text += "=" + *value;
  auto it = tag_ids_.find(text);
  return it == tag_ids_.end() ? -1 : it->second;
}

std::span<const int32_t> ClipIndex::TagClips(int tag) const {
  return std::span<const int32_t>(tag_clips_)
      .subspan(tag_offsets_[tag], tag_offsets_[tag + 1] - tag_offsets_[tag]);
}

std::pair<size_t, size_t> ClipIndex::GroupRange(EntryKind kind, int g) const {
  const size_t k = (static_cast<size_t>(kind) * group_paths_.size() + g) * 2;
  return {group_ranges_[k], group_ranges_[k + 1]};
}

// An entry, one per clip and one per segment, before the entries are stored by columns.
struct ClipIndex::EntryRow {
  uint8_t kind;
  int32_t clip, group, first, last, segment;
  uint8_t gait;
  std::array<float, kFactCount> facts;
};

ClipIndex ClipIndex::Build(std::vector<ClipRecord> clips,
                           const std::vector<SegmentRecord>& segments) {
  ClipIndex index;
  std::sort(clips.begin(), clips.end(), [](const ClipRecord& a, const ClipRecord& b) {
    return a.name != b.name ? a.name < b.name : a.id < b.id;
  });
  index.AddClips(clips);
  index.SetEntries(index.EntryRows(clips, segments));
  return index;
}

void ClipIndex::AddClips(std::vector<ClipRecord>& clips) {
  const int clip_count = static_cast<int>(clips.size());

  // Groups by path.
  for (const ClipRecord& c : clips) group_paths_.push_back(c.group);
  std::sort(group_paths_.begin(), group_paths_.end());
  group_paths_.erase(std::unique(group_paths_.begin(), group_paths_.end()), group_paths_.end());
  auto group_of = [&](const std::string& path) {
    return static_cast<int32_t>(std::lower_bound(group_paths_.begin(), group_paths_.end(), path) -
                                group_paths_.begin());
  };

  // Clips, and their tags as posting lists ("key" and "key=value").
  std::vector<std::vector<int32_t>> postings;
  auto post = [&](const std::string& tag, int32_t c) {
    auto [it, inserted] = tag_ids_.emplace(tag, static_cast<int32_t>(postings.size()));
    if (inserted) postings.emplace_back();
    std::vector<int32_t>& list = postings[it->second];
    if (list.empty() || list.back() != c) list.push_back(c);
  };
  clip_ids_.reserve(clip_count);
  clip_names_.reserve(clip_count);
  clip_groups_.reserve(clip_count);
  for (int32_t c = 0; c < clip_count; ++c) {
    ClipRecord& r = clips[c];
    clip_ids_.push_back(r.id);
    clip_names_.push_back(std::move(r.name));
    clip_groups_.push_back(group_of(r.group));
    ordinal_of_id_.emplace(r.id, c);
    // The derived gait tag never overrides the clip's own.
    if (r.analysed && !r.tags.count("gait")) r.tags.emplace("gait", GaitClassName(r.gait));
    for (const auto& [key, value] : r.tags) {
      post(key, c);
      post(key + "=" + value, c);
    }
  }
  tag_offsets_.push_back(0);
  for (const std::vector<int32_t>& list : postings) {
    tag_clips_.insert(tag_clips_.end(), list.begin(), list.end());
    tag_offsets_.push_back(static_cast<uint32_t>(tag_clips_.size()));
  }
}

std::vector<ClipIndex::EntryRow> ClipIndex::EntryRows(
    const std::vector<ClipRecord>& clips, const std::vector<SegmentRecord>& segments) const {
  std::vector<EntryRow> rows;
  rows.reserve(clips.size() + segments.size());
  for (int32_t c = 0; c < static_cast<int32_t>(clips.size()); ++c) {
    const ClipRecord& r = clips[c];
    EntryRow row{static_cast<uint8_t>(EntryKind::kClip),
                 c,
                 clip_groups_[c],
                 0,
                 std::max(0, r.frame_count - 1),
                 -1,
                 static_cast<uint8_t>(r.gait),
                 {}};
    SetFacts(row.facts, r.facts, r.duration);
    rows.push_back(row);
  }
  for (const SegmentRecord& s : segments) {
    const int c = ClipOrdinal(s.clip_id);
    if (c < 0) continue;
    EntryRow row{static_cast<uint8_t>(EntryKind::kSegment),
                 c,
                 clip_groups_[c],
                 s.first_frame,
                 s.last_frame,
                 s.index,
                 static_cast<uint8_t>(s.gait),
                 {}};
    SetFacts(row.facts, s.facts, s.duration);
    rows.push_back(row);
  }
  std::sort(rows.begin(), rows.end(), [](const EntryRow& a, const EntryRow& b) {
    if (a.kind != b.kind) return a.kind < b.kind;
    if (a.group != b.group) return a.group < b.group;
    const float sa = a.facts[0], sb = b.facts[0];
    const bool na = std::isnan(sa), nb = std::isnan(sb);
    if (na != nb) return nb;  // missing speeds last
    if (!na && sa != sb) return sa < sb;
    if (a.clip != b.clip) return a.clip < b.clip;
    return a.first < b.first;
  });
  return rows;
}

void ClipIndex::SetEntries(const std::vector<EntryRow>& rows) {
  const size_t n = rows.size();
  kinds_.resize(n);
  entry_clips_.resize(n);
  entry_groups_.resize(n);
  first_frames_.resize(n);
  last_frames_.resize(n);
  segments_.resize(n);
  gaits_.resize(n);
  for (std::vector<float>& column : facts_) column.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const EntryRow& r = rows[i];
    kinds_[i] = r.kind;
    entry_clips_[i] = r.clip;
    entry_groups_[i] = r.group;
    first_frames_[i] = r.first;
    last_frames_[i] = r.last;
    segments_[i] = r.segment;
    gaits_[i] = r.gait;
    for (int f = 0; f < kFactCount; ++f) facts_[f][i] = r.facts[f];
  }
  const size_t groups = group_paths_.size();
  group_ranges_.assign(2 * groups * 2, 0);
  for (size_t i = 0; i < n;) {
    size_t end = i;
    while (end < n && rows[end].kind == rows[i].kind && rows[end].group == rows[i].group) ++end;
    const size_t k = (static_cast<size_t>(rows[i].kind) * groups + rows[i].group) * 2;
    group_ranges_[k] = static_cast<uint32_t>(i);
    group_ranges_[k + 1] = static_cast<uint32_t>(end);
    i = end;
  }
  for (int f = 0; f < kFactCount; ++f) {
    spreads_[f] = Spread(facts_[f], FactIsAngle(static_cast<Fact>(f)), kSpreadFloor[f]);
  }
}

Result<ClipIndex> ClipIndex::Load(Library& library) {
  sqlite::Database& db = library.db_;
  // One snapshot for all three reads, unless the caller already holds a transaction.
  const bool own_transaction = sqlite3_get_autocommit(db.handle()) != 0;
  if (own_transaction) {
    MOTIONKB_RETURN_IF_ERROR(db.Exec("BEGIN DEFERRED; SELECT count(*) FROM clips;"));
  }
  struct EndRead {
    sqlite::Database* db;
    ~EndRead() {
      if (db != nullptr) (void)db->Exec("COMMIT");
    }
  } end_read{own_transaction ? &db : nullptr};

  std::vector<ClipRecord> clips;
  std::vector<double> fps_of;
  std::unordered_map<int64_t, size_t> by_id;
  auto rows = db.Prepare(
      "SELECT c.id, c.name, g.path, c.frame_count, c.fps, a.clip_id IS NOT NULL, a.gait_class, "
      // kFactColumns, of the analysis row
      "a.speed, a.stride, a.cadence, a.turn_rate, a.travel_heading, a.travel_direction, "
      "a.vertical_range FROM clips c JOIN groups g ON g.id = c.group_id "
      "LEFT JOIN clip_analysis a ON a.clip_id = c.id");
  if (!rows.ok()) return rows.status();
  Status status;
  while (rows->Step(&status)) {
    ClipRecord r;
    r.id = rows->ColumnInt(0);
    r.name = rows->ColumnText(1);
    r.group = rows->ColumnText(2);
    r.frame_count = static_cast<int>(rows->ColumnInt(3));
    const double fps = rows->ColumnDouble(4);
    r.duration = r.frame_count > 1 ? (r.frame_count - 1) / fps : 0.0;
    r.analysed = rows->ColumnInt(5) != 0;
    r.gait = r.analysed ? GaitOrUnknown(rows->ColumnText(6)) : GaitClass::kUnknown;
    r.facts = ReadFactColumns(*rows, 7);
    by_id.emplace(r.id, clips.size());
    clips.push_back(std::move(r));
    fps_of.push_back(fps);
  }
  if (!status.ok()) return status;

  auto tags = db.Prepare("SELECT clip_id, key, value FROM clip_tags");
  if (!tags.ok()) return tags.status();
  while (tags->Step(&status)) {
    auto it = by_id.find(tags->ColumnInt(0));
    if (it != by_id.end()) clips[it->second].tags.emplace(tags->ColumnText(1), tags->ColumnText(2));
  }
  if (!status.ok()) return status;

  std::vector<SegmentRecord> segments;
  auto segment_rows = db.Prepare("SELECT clip_id, idx, first_frame, last_frame, gait_class, " +
                                 std::string(kFactColumns) + " FROM clip_segments");
  if (!segment_rows.ok()) return segment_rows.status();
  std::string gait_text;
  while (segment_rows->Step(&status)) {
    SegmentRecord s;
    s.clip_id = segment_rows->ColumnInt(0);
    auto it = by_id.find(s.clip_id);
    if (it == by_id.end()) continue;
    s.index = static_cast<int>(segment_rows->ColumnInt(1));
    s.first_frame = static_cast<int>(segment_rows->ColumnInt(2));
    s.last_frame = static_cast<int>(segment_rows->ColumnInt(3));
    s.duration = (s.last_frame - s.first_frame) / fps_of[it->second];
    gait_text = segment_rows->ColumnText(4);
    s.gait = gait_text == "walk"  ? GaitClass::kWalk
             : gait_text == "run" ? GaitClass::kRun
                                  : GaitOrUnknown(gait_text);
    s.facts = ReadFactColumns(*segment_rows, 5);
    segments.push_back(s);
  }
  if (!status.ok()) return status;
  return Build(std::move(clips), segments);
}

}  // namespace motionkb
