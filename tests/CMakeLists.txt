find_package(GTest REQUIRED)
find_package(assimp REQUIRED)
include(GoogleTest)
find_program(MOTIONKB_NODE node)
if(NOT MOTIONKB_NODE)
  set(MOTIONKB_NODE "")
endif()

# The layout (tests/README.md): unit/<layer>/ holds the unit tests of one layer and builds one
# binary that links only that layer's library (and, through it, the layers below);
# integration/ runs the real binary, the service or whole data sets; support/ holds the helpers
# every binary may use. All share test_support and its precompiled headers.
add_library(motionkb_test_support STATIC support/test_support.cpp support/synthetic_gait.cpp
  support/three_joint_bvh.cpp)
# test_support and synthetic_gait need only the motion model: the base and motion unit tests
# link nothing above their layer.
target_link_libraries(motionkb_test_support PUBLIC motionkb_motion GTest::gtest)
# On the one source that needs them, not the target: the shared PCH below is built with the
# target's flags, and GCC uses a PCH only where every macro it was built with is defined.
set_source_files_properties(support/test_support.cpp PROPERTIES COMPILE_DEFINITIONS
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


# Data nobody tuned for: variants of takes (turned, moved, re-rigged with a static root, other
# units and names, other performers), and as BVH text. The variants need only the motion model
# (motionkb_test_variants_motion, for the query unit tests); BvhText needs the BVH writer.
add_library(motionkb_test_variants_motion STATIC support/clip_variants.cpp)
target_link_libraries(motionkb_test_variants_motion PUBLIC motionkb_test_support)
target_precompile_headers(motionkb_test_variants_motion REUSE_FROM motionkb_test_support)
add_library(motionkb_test_variants STATIC support/clip_variants_bvh.cpp)
target_link_libraries(motionkb_test_variants PUBLIC motionkb_test_variants_motion
  motionkb_exporters)
target_precompile_headers(motionkb_test_variants REUSE_FROM motionkb_test_support)
# The query jobs' fixtures and checks that the query unit tests and the Bandai data tests share.
add_library(motionkb_test_query STATIC support/query_checks.cpp)
target_link_libraries(motionkb_test_query PUBLIC motionkb_test_support motionkb_query)
target_precompile_headers(motionkb_test_query REUSE_FROM motionkb_test_support)

# Helpers more than one binary uses, compiled once: glTF fixtures (app, cli and data tests), the
# search tests' library (query and cli tests), the service process (service and crash tests).
add_library(motionkb_test_gltf STATIC support/gltf_test_fixtures.cpp)
target_link_libraries(motionkb_test_gltf PUBLIC motionkb_test_support motionkb_importers)
target_precompile_headers(motionkb_test_gltf REUSE_FROM motionkb_test_support)
add_library(motionkb_test_search STATIC support/search_library.cpp)
target_link_libraries(motionkb_test_search PUBLIC motionkb_test_support motionkb_db)
target_precompile_headers(motionkb_test_search REUSE_FROM motionkb_test_support)
add_library(motionkb_test_service STATIC support/service_support.cpp)
target_link_libraries(motionkb_test_service PUBLIC motionkb_test_support motionkb_api)
target_precompile_headers(motionkb_test_service REUSE_FROM motionkb_test_support)

# ---- Unit tests: one binary per layer, linking that layer's library only. ----

# base/: float and JSON text.
motionkb_test(base_tests
  unit/base/base64_test.cpp
  unit/base/float_text_test.cpp
  unit/base/format_test.cpp
  unit/base/json_text_test.cpp
)
target_link_libraries(base_tests PRIVATE motionkb_base)

# motion/: the model and its math.
motionkb_test(motion_tests
  unit/motion/bspline_test.cpp
  unit/motion/euler_test.cpp
  unit/motion/feet_test.cpp
  unit/motion/forward_kinematics_test.cpp
  unit/motion/group_path_test.cpp
  unit/motion/joint_limits_test.cpp
  unit/motion/keyframe_clip_test.cpp
  unit/motion/skeleton_test.cpp
)
target_link_libraries(motion_tests PRIVATE motionkb_motion)

# db/: the store.
motionkb_test(db_tests
  unit/db/clip_index_test.cpp
  unit/db/frame_blob_test.cpp
  unit/db/library_feet_test.cpp
  unit/db/library_keys_test.cpp
  unit/db/library_test.cpp
  unit/db/text_rules_test.cpp
)
target_link_libraries(db_tests PRIVATE motionkb_db)

# importers/: BVH and JSON clips in, file-name patterns.
motionkb_test(importers_tests
  unit/importers/bvh_reader_test.cpp
  unit/importers/gltf_extras_test.cpp
  unit/importers/name_pattern_test.cpp
)
target_link_libraries(importers_tests PRIVATE motionkb_importers)

# exporters/: BVH out (read back with the BVH reader, the layer below).
motionkb_test(exporters_tests
  unit/exporters/bvh_writer_test.cpp
  unit/exporters/json_clip_test.cpp
)
target_link_libraries(exporters_tests PRIVATE motionkb_exporters)

# query/: search, pose blending, phase, step control, foot planting, facing measures,
# transitions, retiming, quality (synthetic clips and clip_variants; the same checks on Bandai
# takes need the BVH reader and are in data_tests).
motionkb_test(query_tests
  unit/query/clip_analysis_test.cpp
  unit/query/facing_measures_test.cpp
  unit/query/foot_planting_test.cpp
  unit/query/locomotion_blend_test.cpp
  unit/query/motion_quality_test.cpp
  unit/query/phase_test.cpp
  unit/query/path_curve_test.cpp
  unit/query/pose_test.cpp
  unit/query/retime_test.cpp
  unit/query/scene_measures_test.cpp
  unit/query/scene_sync_test.cpp
  unit/query/scene_timing_test.cpp
  unit/query/search_test.cpp
  unit/query/step_control_test.cpp
  unit/query/transition_test.cpp
)
target_link_libraries(query_tests PRIVATE motionkb_query motionkb_test_query motionkb_test_search
  motionkb_test_variants_motion)

# app/: the shared use cases (import, export, output, groups, tags, skeletons and their limits,
# skeleton references, search) and the units whose tests go through them: CSV and glTF reading,
# synthesis over an imported library; disk full and I/O errors at every write of an import and
# a clip save (fault_vfs).
motionkb_test(app_tests
  support/fault_vfs.cpp
  unit/app/clip_operations_test.cpp
  unit/app/csv_table_test.cpp
  unit/app/fault_injection_test.cpp
  unit/app/gltf_analysis_test.cpp
  unit/app/gltf_reader_test.cpp
  unit/app/library_import_test.cpp
  unit/app/manage_groups_test.cpp
  unit/app/manage_skeletons_test.cpp
  unit/app/search_library_test.cpp
  unit/app/plan_output_test.cpp
  unit/app/scene_document_test.cpp
  unit/app/skeleton_reference_test.cpp
  unit/app/synthesis_test.cpp
  unit/app/synthesis_variants_test.cpp
  unit/app/tag_clips_test.cpp
)
target_link_libraries(app_tests PRIVATE motionkb_app motionkb_test_gltf motionkb_test_variants)

# api/: bearer tokens and HTTP framing, without a running service.
motionkb_test(api_tests
  unit/api/auth_test.cpp
  unit/api/http_framing_test.cpp
)
target_link_libraries(api_tests PRIVATE motionkb_api)

# ---- Integration tests: the real binary, the service, whole data sets, reference readers. ----

# The command line through the real binary: import, export, search, sample, transition,
# quality, glTF, JSON clips, limits, naming, and the sample library as `./run demo` imports it.
motionkb_test(cli_tests
  integration/bench_front_door_test.cpp
  integration/blend_cli_test.cpp
  integration/cli_test.cpp
  integration/gltf_cli_test.cpp
  integration/import_naming_test.cpp
  integration/json_cli_test.cpp
  integration/locomotion_cli_test.cpp
  integration/plan_cli_test.cpp
  integration/sample_library_test.cpp
  integration/search_cli_test.cpp
  integration/work_limits_test.cpp
)
target_link_libraries(cli_tests PRIVATE motionkb_api motionkb_test_gltf motionkb_test_search)

# The HTTP service: the real `motionkb serve` on a free loopback port (routes, roles, ETags,
# bad input, limits, concurrency, shutdown), a file per resource.
motionkb_test(service_tests
  support/service_fixture.cpp
  integration/service_auth_test.cpp
  integration/service_blend_test.cpp
  integration/service_clips_test.cpp
  integration/service_export_test.cpp
  integration/service_front_test.cpp
  integration/service_groups_test.cpp
  integration/service_import_test.cpp
  integration/service_joint_limits_test.cpp
  integration/service_library_test.cpp
  integration/service_limits_test.cpp
  integration/service_naming_test.cpp
  integration/service_plan_test.cpp
  integration/service_routes_test.cpp
  integration/service_search_test.cpp
  integration/service_transition_test.cpp
  integration/service_views_test.cpp
)
target_link_libraries(service_tests PRIVATE motionkb_test_service motionkb_bench)  # ConnectFromLoopback

# Real motion capture (the Bandai set: whole-set checks, and the transition, retiming and quality
# checks of the query unit tests on Bandai takes) and external references (Assimp, three.js, the Khronos
# glTF validator, ajv for the JSON clip schema).
motionkb_test(data_tests
  support/assimp_reference.cpp
  integration/bandai_analysis_test.cpp
  integration/bandai_query_test.cpp
  integration/bandai_test.cpp
  integration/gltf_writer_test.cpp
  integration/json_schema_test.cpp
  integration/reference_readers_test.cpp
  integration/scene_schema_test.cpp
)
target_link_libraries(data_tests PRIVATE motionkb_api motionkb_test_gltf motionkb_test_query
  motionkb_bench assimp::assimp)  # MakeBenchmarkClip

# Crash tests: the real `motionkb import` and `motionkb serve` killed with SIGKILL at random
# points (MOTIONKB_CRASH_TRIALS, MOTIONKB_CRASH_SEED; `./run crash-test [TRIALS]` runs more).
motionkb_test(crash_tests
  integration/crash_test.cpp
)
target_link_libraries(crash_tests PRIVATE motionkb_test_service)

# The motion jobs judged on variants of takes from the frames, the Bandai takes among them.
motionkb_test(variants_tests
  integration/clip_variants_test.cpp
  integration/compat_test.cpp
  integration/motion_carrier_test.cpp
  integration/plan_bake_test.cpp
  integration/step_control_variants_test.cpp
)
target_link_libraries(variants_tests PRIVATE motionkb_test_variants motionkb_test_query
  motionkb_api)
