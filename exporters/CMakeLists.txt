# exporters: motion files out (BVH, glTF/GLB, CSV tables, JSON clips) and the meshes they carry (the mannequin, skinned
# OBJ/OFF/PLY/STL bodies). Depends on importers/ for the formats' shared vocabulary.
add_library(motionkb_exporters
  body_mesh.cpp
  bvh_writer.cpp
  csv_writer.cpp
  gltf_writer.cpp
  json_clip_writer.cpp
  mannequin.cpp
  mesh_skinning.cpp
)
target_link_libraries(motionkb_exporters PUBLIC motionkb_importers PRIVATE TinyGLTF::TinyGLTF
                      OpenMeshCore PkgConfig::XXHASH)
# OpenMesh's property vectors push back default-constructed VectorT (uninitialised by design);
# GCC 12 with the sanitizers reports that as -Wmaybe-uninitialized in our instantiations.
set_source_files_properties(mannequin.cpp mesh_skinning.cpp PROPERTIES
  COMPILE_OPTIONS -Wno-maybe-uninitialized)
