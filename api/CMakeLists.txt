# api: the C++ facade over query and importers, and the `motionkb` command line.
add_library(motionkb_api
  bench_import.cpp
  cli.cpp
  format.cpp
  library_import.cpp
)
target_link_libraries(motionkb_api PUBLIC motionkb_query motionkb_importers PRIVATE CLI11::CLI11)

add_executable(motionkb motionkb_main.cpp)
target_link_libraries(motionkb PRIVATE motionkb_api)
