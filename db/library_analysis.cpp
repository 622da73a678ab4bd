// The library's analysis tables (migration 3 in db/library_schema.cpp, docs/library-format.md):
// storing and reading clip analyses, feet overrides and the full-text index.

#include <cctype>
#include <cmath>
#include <optional>
#include <utility>

#include "db/fact_columns.h"
#include "db/library.h"

namespace motionkb {
namespace {

void BindFact(sqlite::Statement& statement, int index, double value) {
  if (std::isfinite(value)) {
    statement.Bind(index, value);
  } else {
    statement.BindNull(index);
  }
}

Result<GaitClass> StoredGait(const std::string& text, int64_t clip_id) {
  auto gait = ParseGaitClass(text);
  if (!gait.ok()) {
    return Status::Corruption("clip #" + std::to_string(clip_id) + ": stored gait class '" + text +
                              "' is unknown");
  }
  return gait;
}

// Min and max of one fact over the cycles.
std::pair<float, float> CycleRange(const ClipAnalysis& a, float MotionFacts::*fact) {
  float lo = a.cycles[0].facts.*fact, hi = lo;
  for (const GaitCycle& c : a.cycles) {
    lo = std::min(lo, c.facts.*fact);
    hi = std::max(hi, c.facts.*fact);
  }
  return {lo, hi};
}

bool AllFinite(std::initializer_list<float> values) {
  for (float v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

struct Library::AnalysisScratch {
  TrackBuffers tracks;
  ClipAnalysis analysis;
  // PutClipAnalysis's statements, prepared once per connection (imports store many).
  sqlite::Statement erase_segments, erase_analysis, insert_analysis, insert_clip_range,
      insert_segment, insert_segment_range;
  bool prepared = false;
};

namespace {

Status Prepare(sqlite::Database& db, sqlite::Statement& slot, std::string_view sql) {
  auto statement = db.Prepare(sql);
  if (!statement.ok()) return statement.status();
  slot = std::move(statement).value();
  return Status::Ok();
}

}  // namespace

Status Library::AnalyzeAndStore(int64_t clip_id, const Clip& clip, const Skeleton& skeleton,
                                bool fresh) {
  auto feet = FeetOf(skeleton);
  if (!feet.ok()) return feet.status();
  if (!analysis_scratch_) analysis_scratch_ = std::make_shared<AnalysisScratch>();
  AnalysisScratch& scratch = *analysis_scratch_;
  MOTIONKB_RETURN_IF_ERROR(
      AnalyzeClip(skeleton, clip, *feet, AnalysisOptions{}, &scratch.analysis, &scratch.tracks));
  return StoreAnalysis(clip_id, scratch.analysis, fresh);
}

Status Library::PutClipAnalysis(int64_t clip_id, const ClipAnalysis& analysis) {
  return StoreAnalysis(clip_id, analysis, /*fresh=*/false);
}

Status Library::StoreAnalysis(int64_t clip_id, const ClipAnalysis& a, bool fresh) {
  if (!analysis_scratch_) analysis_scratch_ = std::make_shared<AnalysisScratch>();
  AnalysisScratch& scratch = *analysis_scratch_;
  if (!scratch.prepared) {
    MOTIONKB_RETURN_IF_ERROR(
        Prepare(db_, scratch.erase_segments, "DELETE FROM clip_segments WHERE clip_id = ?"));
    MOTIONKB_RETURN_IF_ERROR(
        Prepare(db_, scratch.erase_analysis, "DELETE FROM clip_analysis WHERE clip_id = ?"));
    MOTIONKB_RETURN_IF_ERROR(Prepare(
        db_, scratch.insert_analysis,
        "INSERT INTO clip_analysis (clip_id, version, feet, note, gait_class, leg_length, "
        "ground_height, speed, speed_min, speed_max, stride, cadence, turn_rate, turn_angle, "
        "travel_heading, travel_direction, facing_start, facing_end, vertical_range, max_flight, "
        "step_count, contacts) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
        "?, ?, ?)"));
    MOTIONKB_RETURN_IF_ERROR(
        Prepare(db_, scratch.insert_clip_range,
                "INSERT INTO clip_ranges VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
    MOTIONKB_RETURN_IF_ERROR(Prepare(
        db_, scratch.insert_segment,
        "INSERT INTO clip_segments (clip_id, idx, foot, first_frame, last_frame, gait_class, "
        "speed, stride, cadence, turn_rate, travel_heading, travel_direction, vertical_range) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
    MOTIONKB_RETURN_IF_ERROR(
        Prepare(db_, scratch.insert_segment_range,
                "INSERT INTO segment_ranges VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
    scratch.prepared = true;
  }
  // A clip inserted just now (PutClip) has nothing to replace, and its caller's savepoint
  // makes the rows all-or-nothing; otherwise this is a savepoint of its own.
  std::optional<Savepoint> savepoint;
  if (!fresh) {
    auto begun = BeginSavepoint();
    if (!begun.ok()) return begun.status();
    savepoint.emplace(std::move(begun).value());
    // Deleting fires the triggers that remove the R*Tree rows too.
    scratch.erase_segments.Bind(1, clip_id);
    MOTIONKB_RETURN_IF_ERROR(scratch.erase_segments.Run());
    scratch.erase_analysis.Bind(1, clip_id);
    MOTIONKB_RETURN_IF_ERROR(scratch.erase_analysis.Run());
  }

  sqlite::Statement* insert = &scratch.insert_analysis;
  const MotionFacts& f = a.facts;
  insert->Bind(1, clip_id)
      .Bind(2, int64_t{a.version})
      .Bind(3, std::string_view(FeetSourceName(a.feet)))
      .Bind(4, std::string_view(a.note))
      .Bind(5, std::string_view(GaitClassName(a.gait)));
  const float facts[] = {
      a.leg_length,       a.ground_height, f.speed,      a.speed_min,     a.speed_max,
      f.stride,           f.cadence,       f.turn_rate,  a.turn_angle,    f.travel_heading,
      f.travel_direction, a.facing_start,  a.facing_end, f.vertical_range};
  for (size_t i = 0; i < std::size(facts); ++i)
    BindFact(*insert, 6 + static_cast<int>(i), facts[i]);
  insert->Bind(20, double{a.max_flight_seconds})
      .Bind(21, int64_t{a.step_count})
      .Bind(22, std::string_view(ContactsText(a)));
  MOTIONKB_RETURN_IF_ERROR(insert->Run());

  const double duration = a.duration_seconds();
  if (!a.cycles.empty()) {
    const auto speed = CycleRange(a, &MotionFacts::speed);
    const auto stride = CycleRange(a, &MotionFacts::stride);
    const auto cadence = CycleRange(a, &MotionFacts::cadence);
    const auto turn = CycleRange(a, &MotionFacts::turn_rate);
    if (AllFinite({speed.first, speed.second, stride.first, stride.second, cadence.first,
                   cadence.second, turn.first, turn.second})) {
      sqlite::Statement* range = &scratch.insert_clip_range;
      range->Bind(1, clip_id)
          .Bind(2, double{speed.first})
          .Bind(3, double{speed.second})
          .Bind(4, double{stride.first})
          .Bind(5, double{stride.second})
          .Bind(6, double{cadence.first})
          .Bind(7, double{cadence.second})
          .Bind(8, double{turn.first})
          .Bind(9, double{turn.second})
          .Bind(10, duration)
          .Bind(11, duration);
      MOTIONKB_RETURN_IF_ERROR(range->Run());
    }
  }
  if (a.cycles.empty()) return savepoint ? savepoint->Release() : Status::Ok();

  sqlite::Statement* segment = &scratch.insert_segment;
  sqlite::Statement* segment_range = &scratch.insert_segment_range;
  for (size_t i = 0; i < a.cycles.size(); ++i) {
    const GaitCycle& c = a.cycles[i];
    const MotionFacts& cf = c.facts;
    segment->Bind(1, clip_id)
        .Bind(2, static_cast<int64_t>(i))
        .Bind(3, std::string_view(c.foot == Side::kLeft ? "L" : "R"))
        .Bind(4, int64_t{c.first})
        .Bind(5, int64_t{c.last})
        .Bind(6, std::string_view(GaitClassName(c.gait)));
    const float values[] = {cf.speed,          cf.stride,           cf.cadence,       cf.turn_rate,
                            cf.travel_heading, cf.travel_direction, cf.vertical_range};
    for (size_t k = 0; k < std::size(values); ++k) {
      BindFact(*segment, 7 + static_cast<int>(k), values[k]);
    }
    MOTIONKB_RETURN_IF_ERROR(segment->Run());
    if (!AllFinite({cf.speed, cf.stride, cf.cadence, cf.turn_rate})) continue;
    const double cycle_seconds = (c.last - c.first) / a.fps;
    segment_range->Bind(1, db_.LastInsertRowId())
        .Bind(2, double{cf.speed})
        .Bind(3, double{cf.speed})
        .Bind(4, double{cf.stride})
        .Bind(5, double{cf.stride})
        .Bind(6, double{cf.cadence})
        .Bind(7, double{cf.cadence})
        .Bind(8, double{cf.turn_rate})
        .Bind(9, double{cf.turn_rate})
        .Bind(10, cycle_seconds)
        .Bind(11, cycle_seconds);
    MOTIONKB_RETURN_IF_ERROR(segment_range->Run());
  }
  return savepoint ? savepoint->Release() : Status::Ok();
}

Result<ClipAnalysis> Library::GetClipAnalysis(int64_t clip_id) {
  auto row = db_.Prepare(
      "SELECT a.version, a.feet, a.note, a.gait_class, a.leg_length, a.ground_height, a.speed, "
      "a.speed_min, a.speed_max, a.stride, a.cadence, a.turn_rate, a.turn_angle, "
      "a.travel_heading, a.travel_direction, a.facing_start, a.facing_end, a.vertical_range, "
      "a.max_flight, a.step_count, a.contacts, c.frame_count, c.fps, c.name "
      "FROM clip_analysis a JOIN clips c ON c.id = a.clip_id WHERE a.clip_id = ?");
  if (!row.ok()) return row.status();
  row->Bind(1, clip_id);
  Status status;
  if (!row->Step(&status)) {
    if (!status.ok()) return status;
    return Status::NotFound("clip #" + std::to_string(clip_id) +
                            " has no analysis (run 'motionkb analyze')");
  }
  ClipAnalysis a;
  a.version = static_cast<int>(row->ColumnInt(0));
  const std::string feet = row->ColumnText(1);
  a.feet = feet == "names"      ? FeetSource::kNames
           : feet == "override" ? FeetSource::kOverride
                                : FeetSource::kNone;
  a.note = row->ColumnText(2);
  auto gait = StoredGait(row->ColumnText(3), clip_id);
  if (!gait.ok()) return gait.status();
  a.gait = *gait;
  a.leg_length = FactColumn(*row, 4);
  a.ground_height = FactColumn(*row, 5);
  a.facts.speed = FactColumn(*row, 6);
  a.speed_min = FactColumn(*row, 7);
  a.speed_max = FactColumn(*row, 8);
  a.facts.stride = FactColumn(*row, 9);
  a.facts.cadence = FactColumn(*row, 10);
  a.facts.turn_rate = FactColumn(*row, 11);
  a.turn_angle = FactColumn(*row, 12);
  a.facts.travel_heading = FactColumn(*row, 13);
  a.facts.travel_direction = FactColumn(*row, 14);
  a.facing_start = FactColumn(*row, 15);
  a.facing_end = FactColumn(*row, 16);
  a.facts.vertical_range = FactColumn(*row, 17);
  a.max_flight_seconds = static_cast<float>(row->ColumnDouble(18));
  a.step_count = static_cast<int>(row->ColumnInt(19));
  auto contacts = ParseContactsText(row->ColumnText(20));
  if (!contacts.ok()) {
    return Status::Corruption("clip '" + row->ColumnText(23) + "': " + contacts.status().message());
  }
  a.contacts = std::move(contacts).value();
  a.frame_count = static_cast<int>(row->ColumnInt(21));
  a.fps = row->ColumnDouble(22);
  row->Reset();

  auto segments =
      db_.Prepare("SELECT foot, first_frame, last_frame, gait_class, " + std::string(kFactColumns) +
                  " FROM clip_segments WHERE clip_id = ? ORDER BY idx");
  if (!segments.ok()) return segments.status();
  segments->Bind(1, clip_id);
  while (segments->Step(&status)) {
    GaitCycle c;
    c.foot = segments->ColumnText(0) == "L" ? Side::kLeft : Side::kRight;
    c.first = static_cast<int>(segments->ColumnInt(1));
    c.last = static_cast<int>(segments->ColumnInt(2));
    auto cycle_gait = StoredGait(segments->ColumnText(3), clip_id);
    if (!cycle_gait.ok()) return cycle_gait.status();
    c.gait = *cycle_gait;
    c.facts = ReadFactColumns(*segments, 4);
    a.cycles.push_back(c);
  }
  if (!status.ok()) return status;
  return a;
}

Result<ClipAnalysis> Library::ReanalyzeClip(int64_t clip_id) {
  auto clip = ReadClip(clip_id);
  if (!clip.ok()) return clip.status();
  auto skeleton = GetSkeleton(clip->skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  MOTIONKB_RETURN_IF_ERROR(AnalyzeAndStore(clip_id, *clip, *skeleton));
  return analysis_scratch_->analysis;
}

Status Library::AnalyzeUnanalyzedClips() {
  auto rows = db_.Prepare(
      "SELECT id FROM clips c WHERE NOT EXISTS (SELECT 1 FROM clip_analysis a WHERE a.clip_id = "
      "c.id) ORDER BY id");
  if (!rows.ok()) return rows.status();
  std::vector<int64_t> ids;
  Status status;
  while (rows->Step(&status)) ids.push_back(rows->ColumnInt(0));
  if (!status.ok()) return status;
  rows->Reset();
  if (ids.empty()) return Status::Ok();
  auto transaction = BeginTransaction();
  if (!transaction.ok()) return transaction.status();
  for (int64_t id : ids) {
    // A clip whose frames do not read stays unanalysed; `check` reports it.
    auto analysed = ReanalyzeClip(id);
    if (!analysed.ok() && analysed.status().code() == StatusCode::kIoError) {
      return analysed.status();
    }
  }
  return transaction->Commit();
}

Result<std::optional<FeetOverride>> Library::GetFeetOverride(int64_t skeleton_id) {
  auto row = db_.Prepare(
      "SELECT left_foot, left_toe, right_foot, right_toe FROM skeleton_feet WHERE skeleton_id = ?");
  if (!row.ok()) return row.status();
  row->Bind(1, skeleton_id);
  Status status;
  if (!row->Step(&status)) {
    if (!status.ok()) return status;
    return std::optional<FeetOverride>();
  }
  FeetOverride names{row->ColumnText(0), row->ColumnText(1), row->ColumnText(2),
                     row->ColumnText(3)};
  row->Reset();
  return std::optional<FeetOverride>(std::move(names));
}

Status Library::SetFeetOverride(int64_t skeleton_id, const std::optional<FeetOverride>& names) {
  auto skeleton = GetSkeleton(skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  if (!names) {
    auto erase = db_.Prepare("DELETE FROM skeleton_feet WHERE skeleton_id = ?");
    if (!erase.ok()) return erase.status();
    erase->Bind(1, skeleton_id);
    return erase->Run();
  }
  auto feet = FeetFromOverride(*skeleton, *names);
  if (!feet.ok()) return feet.status();
  auto upsert = db_.Prepare(
      "INSERT INTO skeleton_feet (skeleton_id, left_foot, left_toe, right_foot, right_toe) "
      "VALUES (?, ?, ?, ?, ?) ON CONFLICT (skeleton_id) DO UPDATE SET left_foot = "
      "excluded.left_foot, left_toe = excluded.left_toe, right_foot = excluded.right_foot, "
      "right_toe = excluded.right_toe");
  if (!upsert.ok()) return upsert.status();
  upsert->Bind(1, skeleton_id)
      .Bind(2, std::string_view(names->left_foot))
      .Bind(3, std::string_view(names->left_toe))
      .Bind(4, std::string_view(names->right_foot))
      .Bind(5, std::string_view(names->right_toe));
  return upsert->Run();
}

Result<SkeletonFeet> Library::FeetOf(const Skeleton& skeleton) {
  auto names = GetFeetOverride(skeleton.id);
  if (!names.ok()) return names.status();
  return ResolveFeet(skeleton, names->has_value() ? &**names : nullptr);
}

Result<std::vector<int64_t>> Library::MatchClipText(std::string_view words) {
  // Every word (a run of letters, digits or non-ASCII bytes) must prefix-match a token.
  std::string query;
  std::string word;
  auto flush = [&] {
    if (word.empty()) return;
    if (!query.empty()) query += ' ';
    query += '"' + word + "\"*";
    word.clear();
  };
  for (char c : words) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || u >= 0x80) {
      word += c;
    } else {
      flush();
    }
  }
  flush();
  if (query.empty()) {
    return Status::InvalidArgument("text '" + std::string(words) +
                                   "' has no word to search for (letters or digits)");
  }
  auto rows = db_.Prepare("SELECT rowid FROM clip_text WHERE clip_text MATCH ? ORDER BY rowid");
  if (!rows.ok()) return rows.status();
  rows->Bind(1, std::string_view(query));
  std::vector<int64_t> ids;
  Status status;
  while (rows->Step(&status)) ids.push_back(rows->ColumnInt(0));
  if (!status.ok()) return status;
  return ids;
}

}  // namespace motionkb
