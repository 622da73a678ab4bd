# fuzz/: libFuzzer targets, one per reader (fuzz/README.md). Configured only with
# MOTIONKB_BUILD_FUZZERS (the "fuzz" preset), whose build preset builds motionkb_fuzzers alone.

# The readers and the db sources they use, compiled once more with the fuzz flags. Not
# motionkb_importers + motionkb_db: their writers, meshes and SQLite store would double the build
# that `./run test` waits for (mesh_skinning, gltf_writer, mannequin and library alone take as
# long as all of these). A reader that comes to use another source fails to link here: add it.
add_library(motionkb_fuzz_readers STATIC
  ${PROJECT_SOURCE_DIR}/importers/bvh_reader.cpp
  ${PROJECT_SOURCE_DIR}/importers/csv_table.cpp
  ${PROJECT_SOURCE_DIR}/base/file_bytes.cpp
  ${PROJECT_SOURCE_DIR}/base/float_text.cpp
  ${PROJECT_SOURCE_DIR}/importers/gltf_accessors.cpp
  ${PROJECT_SOURCE_DIR}/importers/gltf_animation.cpp
  ${PROJECT_SOURCE_DIR}/importers/gltf_extras.cpp
  ${PROJECT_SOURCE_DIR}/importers/gltf_model.cpp
  ${PROJECT_SOURCE_DIR}/importers/gltf_reader.cpp
  ${PROJECT_SOURCE_DIR}/importers/gltf_skeleton.cpp
  ${PROJECT_SOURCE_DIR}/importers/json_clip.cpp
  ${PROJECT_SOURCE_DIR}/base/json_document.cpp
  ${PROJECT_SOURCE_DIR}/base/json_text.cpp
  ${PROJECT_SOURCE_DIR}/motion/bspline.cpp
  ${PROJECT_SOURCE_DIR}/motion/rotation_spline.cpp
  ${PROJECT_SOURCE_DIR}/motion/clip.cpp
  ${PROJECT_SOURCE_DIR}/motion/clip_analysis.cpp
  ${PROJECT_SOURCE_DIR}/base/content_hash.cpp
  ${PROJECT_SOURCE_DIR}/motion/euler.cpp
  ${PROJECT_SOURCE_DIR}/motion/feet.cpp
  ${PROJECT_SOURCE_DIR}/motion/foot_contacts.cpp
  ${PROJECT_SOURCE_DIR}/motion/group_path.cpp
  ${PROJECT_SOURCE_DIR}/motion/joint_limits.cpp
  ${PROJECT_SOURCE_DIR}/motion/keyframe_clip.cpp
  ${PROJECT_SOURCE_DIR}/motion/names.cpp
  ${PROJECT_SOURCE_DIR}/motion/skeleton_measures.cpp
  ${PROJECT_SOURCE_DIR}/motion/skeleton.cpp
  ${PROJECT_SOURCE_DIR}/base/status.cpp
  ${PROJECT_SOURCE_DIR}/base/utf8.cpp
  ${PROJECT_SOURCE_DIR}/base/work_limits.cpp
)
target_include_directories(motionkb_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(motionkb_fuzz_readers PUBLIC glm::glm PRIVATE TinyGLTF::TinyGLTF
                      PkgConfig::XXHASH)

# The targets' shared helpers, among them the sample humanoid skeleton (data/), embedded so that
# no target reads a file.
set(MOTIONKB_FUZZ_SKELETON_FILE ${PROJECT_SOURCE_DIR}/data/humanoid.skeleton.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MOTIONKB_FUZZ_SKELETON_FILE})
file(READ ${MOTIONKB_FUZZ_SKELETON_FILE} MOTIONKB_FUZZ_SKELETON_TEXT)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/humanoid_document.cpp
     CONTENT "// Generated from data/humanoid.skeleton.json by fuzz/CMakeLists.txt.\n#include \"fuzz/fuzz_support.h\"\nnamespace motionkb::fuzz {\nstd::string_view HumanoidSkeletonDocument() {\n  static constexpr char kDocument[] = R\"mkbskeleton(@MOTIONKB_FUZZ_SKELETON_TEXT@)mkbskeleton\";\n  return {kDocument, sizeof kDocument - 1};\n}\n}  // namespace motionkb::fuzz\n"
     @ONLY)
add_library(motionkb_fuzz_support STATIC fuzz_support.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/humanoid_document.cpp)
target_link_libraries(motionkb_fuzz_support PUBLIC motionkb_fuzz_readers)

add_custom_target(motionkb_fuzzers)

# motionkb_fuzzer(NAME SOURCES file.cpp... [LIBRARIES lib...]) adds the libFuzzer binary
# fuzz_NAME, whose corpus is fuzz/corpus/NAME/ and whose known crashers are fuzz/crashers/NAME/
# (./run fuzz and ./run test find targets by these names). Every target links the readers;
# SOURCES may name more library sources (e.g. ${PROJECT_SOURCE_DIR}/api/service/http_framing.cpp) to
# keep a target off the big motionkb_api library, LIBRARIES more libraries.
function(motionkb_fuzzer name)
  cmake_parse_arguments(PARSE_ARGV 1 FUZZER "" "" "SOURCES;LIBRARIES")
  add_executable(fuzz_${name} ${FUZZER_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE motionkb_fuzz_support ${FUZZER_LIBRARIES})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(motionkb_fuzzers fuzz_${name})
endfunction()

motionkb_fuzzer(bvh SOURCES bvh_fuzzer.cpp)
motionkb_fuzzer(gltf SOURCES gltf_fuzzer.cpp)
motionkb_fuzzer(json_clip SOURCES json_clip_fuzzer.cpp)
motionkb_fuzzer(json_skeleton SOURCES json_skeleton_fuzzer.cpp)
motionkb_fuzzer(csv SOURCES csv_fuzzer.cpp)
motionkb_fuzzer(http_request SOURCES http_request_fuzzer.cpp
                ${PROJECT_SOURCE_DIR}/api/service/http_framing.cpp)

# The seed writer (fuzz/README.md, "Seeds"): the full importers for their writers; on demand.
add_executable(motionkb_make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
target_link_libraries(motionkb_make_seeds PRIVATE motionkb_importers)
