cmake_minimum_required(VERSION 3.25)
project(motionkb VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MOTIONKB_WERROR "Treat warnings as errors" OFF)
option(MOTIONKB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MOTIONKB_BUILD_TESTS "Build the test suite" ON)
# The libFuzzer targets in fuzz/ (clang only; the "fuzz" preset, ./run fuzz). Every library is
# then built with the fuzzer's coverage instrumentation and ASan + UBSan.
option(MOTIONKB_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang)" OFF)

add_compile_options(-Wall -Wextra)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict errors inside std::string's operator+ at -O3 (GCC bug 105329).
  add_compile_options(-Wno-restrict)
endif()
if(MOTIONKB_WERROR)
  add_compile_options(-Werror)
endif()
if(MOTIONKB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(MOTIONKB_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MOTIONKB_BUILD_FUZZERS needs clang++ (libFuzzer); use the fuzz preset")
  endif()
  # fuzzer-no-link: coverage for libFuzzer without its main(); the targets link -fsanitize=fuzzer
  # (fuzz/CMakeLists.txt). UB aborts, so libFuzzer records it as a crash.
  # -Wno-unknown-warning-option: the sources' GCC-only -Wno-... flags.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all -Wno-unknown-warning-option)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(glm REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
find_package(TinyGLTF REQUIRED)
find_package(OpenMesh REQUIRED)

# Layers, lowest first: base <- motion <- db, importers <- exporters; query <- app <- api;
# bench (the motionkb-bench program) over app and the service.
# Includes are rooted at the repository root (docs/architecture.md).
add_subdirectory(base)
add_subdirectory(motion)
add_subdirectory(db)
add_subdirectory(importers)
add_subdirectory(exporters)
add_subdirectory(query)
add_subdirectory(app)
add_subdirectory(api)
add_subdirectory(bench)

if(MOTIONKB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MOTIONKB_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
