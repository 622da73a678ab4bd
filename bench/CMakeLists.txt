# bench: the benchmarks, each printing JSON, as their own program (motionkb-bench) so that the
# motionkb binary carries none of their code; `motionkb bench ARGS` runs it (api/cli/cli_bench.h).
# The library is also linked by the tests that use a benchmark's input (MakeBenchmarkClip) or
# its loopback client (ConnectFromLoopback).
add_library(motionkb_bench
  bench_authoring.cpp
  bench_blend.cpp
  bench_data_version.cpp
  bench_front.cpp
  bench_gltf.cpp
  bench_import.cpp
  bench_locomotion.cpp
  bench_plan.cpp
  bench_search.cpp
  bench_upload.cpp
  loopback_socket.cpp
)
# motionkb_api for the HTTP service (bench_front runs one in-process) and, through it, app/.
target_link_libraries(motionkb_bench PUBLIC motionkb_api)

add_executable(motionkb-bench bench_main.cpp bench_cli.cpp)
target_link_libraries(motionkb-bench PRIVATE motionkb_bench CLI11::CLI11)
# Beside motionkb, where `motionkb bench` looks for it (the folder of /proc/self/exe).
set_target_properties(motionkb-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${PROJECT_BINARY_DIR}/api)
