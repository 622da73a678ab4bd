find_package(GTest REQUIRED)
find_package(assimp REQUIRED)
include(GoogleTest)
find_program(MOTIONKB_NODE node)
if(NOT MOTIONKB_NODE)
  set(MOTIONKB_NODE "")
endif()

# One test binary per layer keeps rebuilds small; all share test_support.
add_library(motionkb_test_support STATIC test_support.cpp synthetic_gait.cpp)
target_link_libraries(motionkb_test_support PUBLIC motionkb_db GTest::gtest)
# On the one source that needs them, not the target: the shared PCH below is built with the
# target's flags, and GCC uses a PCH only where every macro it was built with is defined.
set_source_files_properties(test_support.cpp PROPERTIES COMPILE_DEFINITIONS
  "MOTIONKB_BINARY=\"$<TARGET_FILE:motionkb>\";MOTIONKB_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";MOTIONKB_NODE=\"${MOTIONKB_NODE}\"")
# The tests run both binaries (`motionkb bench ...` runs motionkb-bench).
add_dependencies(motionkb_test_support motionkb motionkb-bench)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # Once <string> comes from the PCH, GCC 12 reports false -Wstringop-overflow and
  # -Warray-bounds errors inside std::string's operator+ (the -Wrestrict bug's family, GCC bugs
  # 105329 and 105651); test code only, the libraries under test keep both warnings.
  target_compile_options(motionkb_test_support PUBLIC -Wno-stringop-overflow -Wno-array-bounds)
endif()
# Every test file parses GoogleTest, and most nlohmann-json and GLM: about 7 s of a test file's
# compile, parsed once here and reused by every test binary (same flags, so the PCH is valid).
target_precompile_headers(motionkb_test_support PRIVATE
  <gtest/gtest.h> <nlohmann/json.hpp> <glm/glm.hpp> <glm/gtc/quaternion.hpp>
  <filesystem> <string> <vector>)

function(motionkb_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE motionkb_test_support GTest::gtest_main)
  target_precompile_headers(${name} REUSE_FROM motionkb_test_support)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# db/: model, math, store.
motionkb_test(db_tests
  base64_test.cpp
  clip_index_test.cpp
  euler_test.cpp
  forward_kinematics_test.cpp
  frame_blob_test.cpp
  group_path_test.cpp
  library_test.cpp
  skeleton_test.cpp
  text_rules_test.cpp
)

# importers/: BVH in and out, file-name patterns.
motionkb_test(importers_tests
  bvh_reader_test.cpp
  bvh_writer_test.cpp
  float_text_test.cpp
  json_text_test.cpp
  name_pattern_test.cpp
)
target_link_libraries(importers_tests PRIVATE motionkb_exporters)

# api/: bearer tokens, folder import and the command line (runs the real binary, and
# `motionkb bench` the real motionkb-bench); disk full
# and I/O errors at every write of an import, a clip save and a token change (fault_vfs).
motionkb_test(api_tests
  auth_test.cpp
  bench_front_door_test.cpp
  cli_test.cpp
  fault_injection_test.cpp
  fault_vfs.cpp
  http_framing_test.cpp
  import_naming_test.cpp
  library_import_test.cpp
)
target_link_libraries(api_tests PRIVATE motionkb_api)

# Real motion capture and external readers (Assimp, three.js).
motionkb_test(mocap_tests
  assimp_reference.cpp
  bandai_test.cpp
  reference_readers_test.cpp
)
target_link_libraries(mocap_tests PRIVATE motionkb_api assimp::assimp)

# glTF, meshes and CSV in and out, with the Khronos validator and three.js as references.
motionkb_test(formats_tests
  csv_table_test.cpp
  gltf_analysis_test.cpp
  gltf_cli_test.cpp
  gltf_extras_test.cpp
  gltf_reader_test.cpp
  gltf_test_fixtures.cpp
  gltf_writer_test.cpp
)
target_link_libraries(formats_tests PRIVATE motionkb_api motionkb_bench)  # MakeBenchmarkClip

# Gait and orientation analysis, indices and search (synthetic gaits and the Bandai set).
motionkb_test(analysis_tests
  bandai_analysis_test.cpp
  clip_analysis_test.cpp
  feet_test.cpp
  search_test.cpp
)
target_link_libraries(analysis_tests PRIVATE motionkb_api)

# The HTTP service: the real `motionkb serve` on a free loopback port (routes, roles, ETags,
# bad input, limits, concurrency, shutdown).
motionkb_test(service_tests
  service_front_test.cpp
  service_library_test.cpp
  service_naming_test.cpp
  service_support.cpp
  service_test.cpp
  service_views_test.cpp
)
target_link_libraries(service_tests PRIVATE motionkb_api motionkb_bench)  # ConnectFromLoopback

# Sampling, pose blending, transitions and motion quality (synthetic clips and the Bandai set);
# the `sample`, `transition` and `quality` commands through the real binary, and the
# clip-making use cases of app/ they run.
motionkb_test(blend_tests
  blend_cli_test.cpp
  clip_operations_test.cpp
  foot_planting_test.cpp
  motion_quality_test.cpp
  pose_test.cpp
  transition_test.cpp
)
target_link_libraries(blend_tests PRIVATE motionkb_api)

# Authoring: B-splines, keyframe clips, joint limits, stored keys and retiming.
motionkb_test(authoring_tests
  bspline_test.cpp
  joint_limits_test.cpp
  keyframe_clip_test.cpp
  library_keys_test.cpp
  retime_test.cpp
)
target_link_libraries(authoring_tests PRIVATE motionkb_query motionkb_exporters)

# Locomotion synthesis: gait phase, phase-aligned blending, speed-parametric synthesis, step
# control and their commands (synthetic gaits and the Bandai set).
motionkb_test(locomotion_tests
  locomotion_blend_test.cpp
  locomotion_cli_test.cpp
  phase_test.cpp
  step_control_test.cpp
  synthesis_test.cpp
)
target_link_libraries(locomotion_tests PRIVATE motionkb_test_variants motionkb_api)

# JSON clip interchange: the reader and writer, its JSON Schema checked by ajv (tests/js), and
# `import`/`export` of .json, `import --limits` and `limits` through the real binary.
motionkb_test(json_tests
  json_cli_test.cpp
  json_clip_test.cpp
  json_schema_test.cpp
  work_limits_test.cpp
)
target_link_libraries(json_tests PRIVATE motionkb_api)

# The sample library (data/*.json): read, baked and analysed as what each clip is; joint
# limits, foot skate, loops; and `motionkb import` of the files as `./run demo` does it.
motionkb_test(samples_tests
  sample_library_test.cpp
)
target_link_libraries(samples_tests PRIVATE motionkb_exporters)
target_link_libraries(samples_tests PRIVATE motionkb_query)

# Crash tests: the real `motionkb import` and `motionkb serve` killed with SIGKILL at random
# points (MOTIONKB_CRASH_TRIALS, MOTIONKB_CRASH_SEED; `./run crash-test [TRIALS]` runs more).
motionkb_test(crash_tests
  crash_test.cpp
  service_support.cpp
)
target_link_libraries(crash_tests PRIVATE motionkb_api)

# Data nobody tuned for: variants of takes (turned, moved, re-rigged with a static root, other
# units and names, other performers) and the motion jobs judged on them from the frames.
add_library(motionkb_test_variants STATIC clip_variants.cpp)
target_link_libraries(motionkb_test_variants PUBLIC motionkb_test_support motionkb_exporters)
target_precompile_headers(motionkb_test_variants REUSE_FROM motionkb_test_support)
motionkb_test(variants_tests
  clip_variants_test.cpp
  motion_carrier_test.cpp
  step_control_variants_test.cpp
  facing_measures_test.cpp
  synthesis_variants_test.cpp
  compat_test.cpp
)
target_link_libraries(variants_tests PRIVATE motionkb_test_variants motionkb_api)
