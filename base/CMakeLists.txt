# base: the small helpers every layer shares (Status, UTF-8, base64url, hashes, angles,
# statistics, JSON text, float text, file bytes, work limits, human-readable figures). Includes
# no other layer.
add_library(motionkb_base
  base64.cpp
  content_hash.cpp
  file_bytes.cpp
  float_text.cpp
  format.cpp
  json_document.cpp
  json_text.cpp
  statistics.cpp
  status.cpp
  utf8.cpp
  work_limits.cpp
)
target_include_directories(motionkb_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(motionkb_base PRIVATE PkgConfig::XXHASH)
