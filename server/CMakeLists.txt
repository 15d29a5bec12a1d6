find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# MATLAB .mat files (server/io); Debian's matio brings HDF5 (v7.3) and zlib (compressed v7).
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
# fftuned export/import (server/io/history_archive.cc): gzip-compressed tar files.
pkg_check_modules(LIBARCHIVE REQUIRED IMPORTED_TARGET libarchive)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)

configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/server/version.h @ONLY)

file(GLOB_RECURSE FFTUNE_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER FFTUNE_SERVER_SOURCES EXCLUDE REGEX "/(main|demo_main)\\.cc$")
add_library(fftune_server STATIC ${FFTUNE_SERVER_SOURCES})
target_include_directories(fftune_server PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(fftune_server PUBLIC fftune_core fftune_storage fftune_web nlohmann_json::nlohmann_json
                      spdlog::spdlog PkgConfig::HTTPLIB PkgConfig::MATIO PkgConfig::LIBARCHIVE OpenSSL::Crypto)
fftune_set_warnings(fftune_server)
fftune_precompile(fftune_server Eigen/Dense nlohmann/json.hpp httplib.h spdlog/spdlog.h string vector optional)

# The OpenAPI document's endpoint descriptions (server/api/openapi_api.cc), embedded in the
# binary at build time: the daemon reads no files at run time.
set(FFTUNE_OPENAPI_JSON ${CMAKE_CURRENT_SOURCE_DIR}/api/openapi/paths.json)
set(FFTUNE_OPENAPI_CC ${CMAKE_CURRENT_BINARY_DIR}/generated/server/openapi_paths.cc)
add_custom_command(OUTPUT ${FFTUNE_OPENAPI_CC}
                   COMMAND ${CMAKE_COMMAND} -DINPUT=${FFTUNE_OPENAPI_JSON} -DOUTPUT=${FFTUNE_OPENAPI_CC}
                           -DFUNCTION=openapi_description_json -P ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
                   DEPENDS ${FFTUNE_OPENAPI_JSON} ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
                   COMMENT "Embedding server/api/openapi/paths.json")
target_sources(fftune_server PRIVATE ${FFTUNE_OPENAPI_CC})

add_executable(fftuned main.cc)
target_link_libraries(fftuned PRIVATE fftune_server CLI11::CLI11)
fftune_set_warnings(fftuned)

add_executable(fftune_demo demo_main.cc)
target_link_libraries(fftune_demo PRIVATE fftune_core)
fftune_set_warnings(fftune_demo)
