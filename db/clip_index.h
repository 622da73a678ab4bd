#pragma once
// The in-memory index that answers searches: every clip and every gait cycle (segment) of the
// library as one entry, with its facts in structure-of-arrays columns. Built at open from the
// analysis tables (Load) or from records in memory (Build); immutable afterwards, so any
// number of threads may read one index. It is a snapshot: rebuild it after writes.
//
// Entries are ordered by kind (clips first), then group, then speed (missing last), so that a
// type filter is a few contiguous ranges and a speed range a binary search within each.
// query/search.h runs filters and ranking over it.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "base/status.h"
#include "motion/clip_analysis.h"

namespace motionkb {

class Library;

// The facts an entry carries, one index column each. Units: speed m/s, stride m, cadence
// steps per minute, turn rate rad/s, headings and directions rad, duration s.
enum class Fact : uint8_t {
  kSpeed,
  kStride,
  kCadence,
  kTurnRate,
  kTravelHeading,    // world, atan2(x, z)
  kTravelDirection,  // relative to the facing, 0 forward, +pi/2 left
  kDuration,
};
inline constexpr int kFactCount = 7;
const char* FactName(Fact fact);  // "speed", "stride", ... (snake case)
bool FactIsAngle(Fact fact);      // headings and directions compare on the circle

enum class EntryKind : uint8_t { kClip, kSegment };

class ClipIndex {
 public:
  // One clip as Build takes it.
  struct ClipRecord {
    int64_t id = 0;
    std::string name;
    std::string group;
    std::map<std::string, std::string> tags;
    int frame_count = 0;
    double duration = 0.0;                 // seconds
    GaitClass gait = GaitClass::kUnknown;  // derived; also the tag gait=<class> unless the
                                           // clip has its own gait tag
    bool analysed = false;                 // false: no analysis stored, gait gives no tag
    MotionFacts facts;
  };
  // One gait cycle of a clip.
  struct SegmentRecord {
    int64_t clip_id = 0;
    int index = 0;  // the cycle's number within its clip
    int first_frame = 0, last_frame = 0;
    double duration = 0.0;  // seconds
    GaitClass gait = GaitClass::kUnknown;
    MotionFacts facts;
  };

  ClipIndex() = default;
  // From the library's tables (one read transaction).
  static Result<ClipIndex> Load(Library& library);
  // From records; segments of unknown clips are dropped.
  static ClipIndex Build(std::vector<ClipRecord> clips, const std::vector<SegmentRecord>& segments);

  // --- clips, ordered by name: ordinal c in [0, clip_count())
  int clip_count() const { return static_cast<int>(clip_ids_.size()); }
  int64_t clip_id(int c) const { return clip_ids_[c]; }
  const std::string& clip_name(int c) const { return clip_names_[c]; }
  int clip_group(int c) const { return clip_groups_[c]; }
  // The clip ordinal of a library id, or -1.
  int ClipOrdinal(int64_t id) const;

  // --- groups, ordered by path
  int group_count() const { return static_cast<int>(group_paths_.size()); }
  const std::string& group_path(int g) const { return group_paths_[g]; }

  // --- tags: "key" (any value) and "key=value" are both looked up; -1 when no clip has it.
  int FindTag(std::string_view key, const std::optional<std::string>& value) const;
  // Clip ordinals carrying the tag, ascending.
  std::span<const int32_t> TagClips(int tag) const;

  // --- entries
  size_t entry_count() const { return kinds_.size(); }
  // Entries of `kind` in group `g`: [begin, end).
  std::pair<size_t, size_t> GroupRange(EntryKind kind, int g) const;
  EntryKind kind(size_t i) const { return static_cast<EntryKind>(kinds_[i]); }
  int entry_clip(size_t i) const { return entry_clips_[i]; }
  int entry_group(size_t i) const { return entry_groups_[i]; }
  int first_frame(size_t i) const { return first_frames_[i]; }
  int last_frame(size_t i) const { return last_frames_[i]; }
  int segment_index(size_t i) const { return segments_[i]; }  // -1 for clips
  GaitClass gait(size_t i) const { return static_cast<GaitClass>(gaits_[i]); }
  float fact(Fact f, size_t i) const { return facts_[static_cast<int>(f)][i]; }
  std::span<const float> column(Fact f) const { return facts_[static_cast<int>(f)]; }
  std::span<const uint8_t> gait_column() const { return gaits_; }
  std::span<const int32_t> clip_column() const { return entry_clips_; }
  // How widely a fact varies over the entries (standard deviation; circular for angles), with
  // a floor so that ranking never divides by ~0. Ranking divides distances by it.
  float spread(Fact f) const { return spreads_[static_cast<int>(f)]; }

 private:
  struct EntryRow;  // an entry before the entries are stored by columns
  // The steps of Build over clips ordered by name: the groups, the clips and their tags'
  // posting lists; the entries of the clips and the segments of known clips, ordered by kind,
  // group and speed; those stored by columns with each group's ranges and the facts' spreads.
  void AddClips(std::vector<ClipRecord>& clips);
  std::vector<EntryRow> EntryRows(const std::vector<ClipRecord>& clips,
                                  const std::vector<SegmentRecord>& segments) const;
  void SetEntries(const std::vector<EntryRow>& rows);

  std::vector<int64_t> clip_ids_;
  std::vector<std::string> clip_names_;
  std::vector<int32_t> clip_groups_;
  std::unordered_map<int64_t, int32_t> ordinal_of_id_;
  std::vector<std::string> group_paths_;
  std::unordered_map<std::string, int32_t> tag_ids_;
  std::vector<uint32_t> tag_offsets_;  // CSR: clips of tag t are tag_clips_[offsets[t]..[t+1])
  std::vector<int32_t> tag_clips_;
  std::vector<uint32_t> group_ranges_;  // [(kind * groups + g) * 2]: begin, end

  std::vector<uint8_t> kinds_;
  std::vector<int32_t> entry_clips_;
  std::vector<int32_t> entry_groups_;
  std::vector<int32_t> first_frames_;
  std::vector<int32_t> last_frames_;
  std::vector<int32_t> segments_;
  std::vector<uint8_t> gaits_;
  std::array<std::vector<float>, kFactCount> facts_;
  std::array<float, kFactCount> spreads_{};
};

}  // namespace motionkb
