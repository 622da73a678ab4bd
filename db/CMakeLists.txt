# db: the store. The SQLite library file, its schema, the frame and keyframe blobs and the
# in-memory clip index. Knows nothing of file formats.
add_library(motionkb_db
  clip_index.cpp
  fact_columns.cpp
  frame_blob.cpp
  keyframe_blob.cpp
  library.cpp
  library_analysis.cpp
  library_check.cpp
  library_clips.cpp
  library_groups.cpp
  library_schema.cpp
  library_skeletons.cpp
  sqlite.cpp
)
target_link_libraries(motionkb_db PUBLIC motionkb_motion SQLite::SQLite3 PRIVATE PkgConfig::XXHASH)
