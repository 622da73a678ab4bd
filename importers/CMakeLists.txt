# importers: files in and out (BVH now). Depends on db only; knows nothing of SQLite.
add_library(motionkb_importers
  bvh_reader.cpp
  bvh_writer.cpp
  float_text.cpp
  name_pattern.cpp
)
target_link_libraries(motionkb_importers PUBLIC motionkb_db)
