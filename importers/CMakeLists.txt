# importers: files in and out (BVH, glTF, CSV, meshes). Depends on db only; knows nothing of
# SQLite.
add_library(motionkb_importers
  body_mesh.cpp
  bvh_reader.cpp
  bvh_writer.cpp
  csv_table.cpp
  file_bytes.cpp
  float_text.cpp
  gltf_extras.cpp
  gltf_reader.cpp
  gltf_writer.cpp
  json_clip.cpp
  json_text.cpp
  mannequin.cpp
  mesh_skinning.cpp
  name_pattern.cpp
)
target_link_libraries(motionkb_importers PUBLIC motionkb_db PRIVATE TinyGLTF::TinyGLTF OpenMeshCore
                      PkgConfig::XXHASH)
# OpenMesh's property vectors push back default-constructed VectorT (uninitialised by design);
# GCC 12 with the sanitizers reports that as -Wmaybe-uninitialized in our instantiations.
set_source_files_properties(mannequin.cpp mesh_skinning.cpp PROPERTIES
  COMPILE_OPTIONS -Wno-maybe-uninitialized)
