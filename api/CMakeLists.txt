# api: the two shells over app/ -- the `motionkb` command line (cli/) and the HTTP service
# (service/) -- and the binary that composes them. The benchmarks are a program of their own
# (bench/, motionkb-bench); `motionkb bench` runs it (cli/cli_bench.h).
add_library(motionkb_api
  cli/cli.cpp
  cli/cli_analysis.cpp
  cli/cli_authoring.cpp
  cli/cli_bench.cpp
  cli/cli_blend.cpp
  cli/cli_locomotion.cpp
  cli/cli_plan.cpp
  cli/cli_skeleton.cpp
  cli/cli_support.cpp
  serve_cli.cpp
  # The HTTP service (motionkb serve). Its framework: the listener and request framing, roles,
  # problem details, the dispatcher, the readers of query parameters and bodies, answers.
  service/auth.cpp
  service/clip_limits.cpp
  service/http_framing.cpp
  service/http_front.cpp
  service/library_access.cpp
  service/made_clip.cpp
  service/problem.cpp
  service/request_bodies.cpp
  service/request_params.cpp
  service/responses.cpp
  service/routes.cpp
  service/server.cpp
  service/resource_views.cpp
  # Its handlers, one file per resource.
  service/handlers_blend.cpp
  service/handlers_clips.cpp
  service/handlers_frames.cpp
  service/handlers_groups.cpp
  service/handlers_import.cpp
  service/handlers_plan.cpp
  service/handlers_search.cpp
  service/handlers_service.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp
)
target_link_libraries(motionkb_api PUBLIC motionkb_app PRIVATE CLI11::CLI11)

# The service: cpp-httplib (Debian's shared build; its Cflags carry the feature macros the
# library was built with) and libcrypto for SHA-256 token hashes.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto)
find_package(Threads REQUIRED)
target_link_libraries(motionkb_api PUBLIC PkgConfig::HTTPLIB PRIVATE PkgConfig::LIBCRYPTO
                      Threads::Threads)
# api/service/openapi.json is embedded in the binary and served at /v1/openapi.json.
set(MOTIONKB_OPENAPI_FILE ${CMAKE_CURRENT_SOURCE_DIR}/service/openapi.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MOTIONKB_OPENAPI_FILE})
file(READ ${MOTIONKB_OPENAPI_FILE} MOTIONKB_OPENAPI_TEXT)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp
     CONTENT "// Generated from api/service/openapi.json by api/CMakeLists.txt.\n#include \"api/service/server.h\"\nnamespace motionkb {\nstd::string_view OpenApiDocument() {\n  static constexpr char kDocument[] = R\"mkbopenapi(@MOTIONKB_OPENAPI_TEXT@)mkbopenapi\";\n  return {kDocument, sizeof kDocument - 1};\n}\n}  // namespace motionkb\n"
     @ONLY)

add_executable(motionkb motionkb_main.cpp)
target_link_libraries(motionkb PRIVATE motionkb_api)
