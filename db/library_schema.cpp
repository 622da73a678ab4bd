#include "db/library_schema.h"

#include <array>

namespace motionkb {
namespace {

constexpr std::string_view kVersion1 = R"sql(
CREATE TABLE library_info (
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL
) WITHOUT ROWID;

CREATE TABLE skeletons (
  id            INTEGER PRIMARY KEY,
  name          TEXT NOT NULL,
  joint_count   INTEGER NOT NULL CHECK (joint_count > 0),
  unit_scale    REAL NOT NULL CHECK (unit_scale > 0),
  structure_key TEXT NOT NULL,  -- content hash of joint names and parents, for de-duplication
  created_at    TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
CREATE INDEX skeletons_by_structure ON skeletons (structure_key);

CREATE TABLE joints (
  skeleton_id INTEGER NOT NULL REFERENCES skeletons (id) ON DELETE CASCADE,
  idx         INTEGER NOT NULL,
  name        TEXT NOT NULL,
  parent      INTEGER NOT NULL,
  offset_x    REAL NOT NULL,
  offset_y    REAL NOT NULL,
  offset_z    REAL NOT NULL,
  limit_order TEXT,  -- NULL: no limits; else an Euler order and six angles in radians
  limit_min_0 REAL, limit_min_1 REAL, limit_min_2 REAL,
  limit_max_0 REAL, limit_max_1 REAL, limit_max_2 REAL,
  PRIMARY KEY (skeleton_id, idx),
  UNIQUE (skeleton_id, name)
) WITHOUT ROWID;

CREATE TABLE end_sites (
  skeleton_id INTEGER NOT NULL REFERENCES skeletons (id) ON DELETE CASCADE,
  idx         INTEGER NOT NULL,
  parent      INTEGER NOT NULL,
  offset_x    REAL NOT NULL,
  offset_y    REAL NOT NULL,
  offset_z    REAL NOT NULL,
  PRIMARY KEY (skeleton_id, idx)
) WITHOUT ROWID;

CREATE TABLE groups (
  id          INTEGER PRIMARY KEY,
  path        TEXT NOT NULL UNIQUE,  -- '' is the top level
  parent_id   INTEGER REFERENCES groups (id),
  description TEXT NOT NULL DEFAULT ''
);
INSERT INTO groups (id, path, parent_id) VALUES (1, '', NULL);

CREATE TABLE clips (
  id               INTEGER PRIMARY KEY,
  name             TEXT NOT NULL UNIQUE,
  group_id         INTEGER NOT NULL REFERENCES groups (id),
  skeleton_id      INTEGER NOT NULL REFERENCES skeletons (id),
  fps              REAL NOT NULL CHECK (fps > 0),
  frame_count      INTEGER NOT NULL CHECK (frame_count > 0),
  joint_count      INTEGER NOT NULL CHECK (joint_count > 0),
  has_translations INTEGER NOT NULL,
  description      TEXT NOT NULL DEFAULT '',
  source_file      TEXT NOT NULL DEFAULT '',
  content_hash     TEXT NOT NULL DEFAULT '',
  created_at       TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
CREATE INDEX clips_by_group ON clips (group_id, name);
CREATE INDEX clips_by_skeleton ON clips (skeleton_id);

CREATE TABLE clip_tags (
  clip_id INTEGER NOT NULL REFERENCES clips (id) ON DELETE CASCADE,
  key     TEXT NOT NULL,
  value   TEXT NOT NULL,
  PRIMARY KEY (clip_id, key)
) WITHOUT ROWID;
CREATE INDEX clip_tags_by_key ON clip_tags (key, value);

CREATE TABLE clip_frames (
  clip_id        INTEGER PRIMARY KEY REFERENCES clips (id) ON DELETE CASCADE,
  layout_version INTEGER NOT NULL,
  data           BLOB NOT NULL
);
)sql";

// The service: clip revisions (PUT /v1/clips/{id} makes a new one) and API tokens (stored as
// hashes only). Every existing clip becomes revision 1.
constexpr std::string_view kServiceRevisionsAndTokens = R"sql(
ALTER TABLE clips ADD COLUMN revision INTEGER NOT NULL DEFAULT 1;

CREATE TABLE clip_revisions (
  id               INTEGER PRIMARY KEY,
  clip_id          INTEGER NOT NULL REFERENCES clips (id) ON DELETE CASCADE,
  revision         INTEGER NOT NULL CHECK (revision > 0),
  skeleton_id      INTEGER NOT NULL REFERENCES skeletons (id),
  fps              REAL NOT NULL,
  frame_count      INTEGER NOT NULL,
  joint_count      INTEGER NOT NULL,
  has_translations INTEGER NOT NULL,
  source_file      TEXT NOT NULL DEFAULT '',
  content_hash     TEXT NOT NULL DEFAULT '',
  author           TEXT NOT NULL DEFAULT '',  -- the token name that saved it; '' for imports
  created_at       TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  layout_version   INTEGER,  -- with data: the frames of a superseded revision
  data             BLOB,     -- NULL for the current revision (its frames are in clip_frames)
  UNIQUE (clip_id, revision)
);
INSERT INTO clip_revisions (clip_id, revision, skeleton_id, fps, frame_count, joint_count,
                            has_translations, source_file, content_hash, created_at)
  SELECT id, 1, skeleton_id, fps, frame_count, joint_count, has_translations, source_file,
         content_hash, created_at FROM clips;

CREATE TABLE api_tokens (
  id         INTEGER PRIMARY KEY,
  name       TEXT NOT NULL DEFAULT '',
  role       TEXT NOT NULL CHECK (role IN ('reader', 'author', 'admin')),
  token_hash TEXT NOT NULL UNIQUE,  -- 'sha256:' + hex; the token itself is never stored
  created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
)sql";

// Gait and orientation analysis (motion/clip_analysis.h, docs/analysis.md): per-clip facts with
// the derived gait class, gait cycles as searchable segments, R*Trees over their fact ranges,
// full-text search over clip names and descriptions, and per-skeleton feet overrides.
// Clips stored before this migration are analysed when the library is next opened for
// writing (Library::Open).
constexpr std::string_view kAnalysisAndSearch = R"sql(
CREATE TABLE skeleton_feet (
  skeleton_id INTEGER PRIMARY KEY REFERENCES skeletons (id) ON DELETE CASCADE,
  left_foot   TEXT NOT NULL,
  left_toe    TEXT NOT NULL DEFAULT '',  -- '' when the skeleton has no toe joint
  right_foot  TEXT NOT NULL,
  right_toe   TEXT NOT NULL DEFAULT ''
) WITHOUT ROWID;

-- One row per clip; NULL facts could not be measured.
CREATE TABLE clip_analysis (
  clip_id          INTEGER PRIMARY KEY REFERENCES clips (id) ON DELETE CASCADE,
  version          INTEGER NOT NULL,  -- kAnalysisVersion of the rules that made it
  feet             TEXT NOT NULL CHECK (feet IN ('names', 'override', 'none')),
  note             TEXT NOT NULL DEFAULT '',  -- why there are no gait facts
  gait_class       TEXT NOT NULL,  -- derived: unknown, stationary, walk, run, jump
  leg_length       REAL,  -- m
  ground_height    REAL,  -- m
  speed            REAL,  -- m/s
  speed_min        REAL,  -- m/s, over the gait cycles
  speed_max        REAL,
  stride           REAL,  -- m
  cadence          REAL,  -- steps per minute
  turn_rate        REAL,  -- rad/s, positive = left
  turn_angle       REAL,  -- rad
  travel_heading   REAL,  -- rad, atan2(x, z) in the world
  travel_direction REAL,  -- rad relative to the facing, positive = left
  facing_start     REAL,  -- rad
  facing_end       REAL,  -- rad
  vertical_range   REAL,  -- m
  max_flight       REAL NOT NULL DEFAULT 0,  -- s
  step_count       INTEGER NOT NULL DEFAULT 0,
  contacts         TEXT NOT NULL DEFAULT ''  -- 'L 10-27* 44-61* | R 0-14 27-46*' (* = step)
);

-- The gait cycles of each clip: from a contact onset of `foot` to its next onset.
CREATE TABLE clip_segments (
  id               INTEGER PRIMARY KEY,
  clip_id          INTEGER NOT NULL REFERENCES clips (id) ON DELETE CASCADE,
  idx              INTEGER NOT NULL,
  foot             TEXT NOT NULL CHECK (foot IN ('L', 'R')),
  first_frame      INTEGER NOT NULL,
  last_frame       INTEGER NOT NULL CHECK (last_frame >= first_frame),
  gait_class       TEXT NOT NULL,
  speed            REAL,
  stride           REAL,
  cadence          REAL,
  turn_rate        REAL,
  travel_heading   REAL,
  travel_direction REAL,
  vertical_range   REAL,
  UNIQUE (clip_id, idx)
);

-- Fact ranges for range queries in SQL: a clip's box spans its cycles; a segment's is a point.
-- Only entries with every one of these facts have a row (not stationary clips, not clips
-- without feet).
CREATE VIRTUAL TABLE clip_ranges USING rtree(
  clip_id, speed_min, speed_max, stride_min, stride_max, cadence_min, cadence_max,
  turn_rate_min, turn_rate_max, duration_min, duration_max);
CREATE VIRTUAL TABLE segment_ranges USING rtree(
  segment_id, speed_min, speed_max, stride_min, stride_max, cadence_min, cadence_max,
  turn_rate_min, turn_rate_max, duration_min, duration_max);
CREATE TRIGGER clip_analysis_ranges_delete AFTER DELETE ON clip_analysis BEGIN
  DELETE FROM clip_ranges WHERE clip_id = old.clip_id;
END;
CREATE TRIGGER clip_segments_ranges_delete AFTER DELETE ON clip_segments BEGIN
  DELETE FROM segment_ranges WHERE segment_id = old.id;
END;

-- Full text over names and descriptions, kept in step with `clips` by triggers.
CREATE VIRTUAL TABLE clip_text USING fts5(name, description, content='clips', content_rowid='id');
CREATE TRIGGER clips_text_insert AFTER INSERT ON clips BEGIN
  INSERT INTO clip_text (rowid, name, description) VALUES (new.id, new.name, new.description);
END;
CREATE TRIGGER clips_text_delete AFTER DELETE ON clips BEGIN
  INSERT INTO clip_text (clip_text, rowid, name, description)
    VALUES ('delete', old.id, old.name, old.description);
END;
CREATE TRIGGER clips_text_update AFTER UPDATE OF name, description ON clips BEGIN
  INSERT INTO clip_text (clip_text, rowid, name, description)
    VALUES ('delete', old.id, old.name, old.description);
  INSERT INTO clip_text (rowid, name, description) VALUES (new.id, new.name, new.description);
END;
INSERT INTO clip_text (clip_text) VALUES ('rebuild');
)sql";

// Keyframe clips (motion/keyframe_clip.h): the authored keys behind a clip's baked frames, one
// BLOB per clip (docs/library-format.md, "Keyframe clips"). Only the current revision's keys
// are kept; a clip stored as dense frames has no row. IF NOT EXISTS: tests that rewind a
// file's schema_version to replay older migrations leave this table in place.
constexpr std::string_view kKeyframeClips = R"sql(
CREATE TABLE IF NOT EXISTS clip_keys (
  clip_id        INTEGER PRIMARY KEY REFERENCES clips (id) ON DELETE CASCADE,
  layout_version INTEGER NOT NULL,
  data           BLOB NOT NULL
);
)sql";

constexpr std::array<std::string_view, 4> kMigrations = {kVersion1, kServiceRevisionsAndTokens,
                                                         kAnalysisAndSearch, kKeyframeClips};

}  // namespace

std::span<const std::string_view> LibraryMigrations() { return kMigrations; }

}  // namespace motionkb
