# importers: motion files in (BVH, glTF, CSV, JSON clips) and the formats' shared vocabulary.
# Depends on motion/ and base/ only; knows nothing of the store.
add_library(motionkb_importers
  bvh_reader.cpp
  csv_table.cpp
  gltf_accessors.cpp
  gltf_animation.cpp
  gltf_extras.cpp
  gltf_model.cpp
  gltf_reader.cpp
  gltf_skeleton.cpp
  json_clip.cpp
  name_pattern.cpp
)
target_link_libraries(motionkb_importers PUBLIC motionkb_motion PRIVATE TinyGLTF::TinyGLTF
                      PkgConfig::XXHASH)
