# api: the C++ facade over query and importers, and the `motionkb` command line.
add_library(motionkb_api
  bench_authoring.cpp
  bench_blend.cpp
  bench_front.cpp
  bench_gltf.cpp
  bench_import.cpp
  bench_locomotion.cpp
  bench_search.cpp
  bench_upload.cpp
  cli.cpp
  cli_analysis.cpp
  cli_blend.cpp
  cli_authoring.cpp
  cli_locomotion.cpp
  cli_skeleton.cpp
  clip_operations.cpp
  clip_output.cpp
  format.cpp
  json_views.cpp
  library_export.cpp
  library_import.cpp
  # The HTTP service (motionkb serve): framework, routes, roles, problem details.
  auth.cpp
  http_framing.cpp
  http_front.cpp
  problem.cpp
  routes.cpp
  serve_cli.cpp
  server.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp
)
target_link_libraries(motionkb_api PUBLIC motionkb_query motionkb_importers PRIVATE CLI11::CLI11)

# The service: cpp-httplib (Debian's shared build; its Cflags carry the feature macros the
# library was built with) and libcrypto for SHA-256 token hashes.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto)
find_package(Threads REQUIRED)
target_link_libraries(motionkb_api PUBLIC PkgConfig::HTTPLIB PRIVATE PkgConfig::LIBCRYPTO
                      Threads::Threads)
# api/openapi.json is embedded in the binary and served at /v1/openapi.json.
set(MOTIONKB_OPENAPI_FILE ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MOTIONKB_OPENAPI_FILE})
file(READ ${MOTIONKB_OPENAPI_FILE} MOTIONKB_OPENAPI_TEXT)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp
     CONTENT "// Generated from api/openapi.json by api/CMakeLists.txt.\n#include \"api/server.h\"\nnamespace motionkb {\nstd::string_view OpenApiDocument() {\n  static constexpr char kDocument[] = R\"mkbopenapi(@MOTIONKB_OPENAPI_TEXT@)mkbopenapi\";\n  return {kDocument, sizeof kDocument - 1};\n}\n}  // namespace motionkb\n"
     @ONLY)

add_executable(motionkb motionkb_main.cpp)
target_link_libraries(motionkb PRIVATE motionkb_api)
