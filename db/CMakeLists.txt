# db: the data model, forward kinematics and the SQLite store. Knows nothing of file formats.
add_library(motionkb_db
  bspline.cpp
  clip.cpp
  clip_analysis.cpp
  clip_index.cpp
  content_hash.cpp
  euler.cpp
  feet.cpp
  forward_kinematics.cpp
  motion_carrier.cpp
  frame_blob.cpp
  group_path.cpp
  joint_limits.cpp
  keyframe_blob.cpp
  keyframe_clip.cpp
  library.cpp
  library_analysis.cpp
  library_schema.cpp
  names.cpp
  retarget.cpp
  skeleton.cpp
  sqlite.cpp
  status.cpp
  utf8.cpp
  work_limits.cpp
)
target_include_directories(motionkb_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(motionkb_db PUBLIC glm::glm SQLite::SQLite3 PRIVATE PkgConfig::XXHASH)
