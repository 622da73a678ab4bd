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

constexpr std::array<std::string_view, 1> kMigrations = {kVersion1};

}  // namespace

std::span<const std::string_view> LibraryMigrations() { return kMigrations; }

}  // namespace motionkb
