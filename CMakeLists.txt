cmake_minimum_required(VERSION 3.25)
project(seekmap VERSION 0.1.0 LANGUAGES CXX)

# seekmap: a map a domestic robot can talk about. See README.md.
# Every executable lands in build/bin/ (tooling outside the repo relies on
# the names seekmapd, seekmap and seekmap-eval and on that path).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SEEKMAP_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(SEEKMAP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SEEKMAP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SEEKMAP_BUILD_BENCHMARKS "Build the Google Benchmark targets" OFF)
# Only the test binaries labelled "fast" (the sanitizer pass runs no others,
# so it need not build the integration and real-data suites).
option(SEEKMAP_FAST_TESTS_ONLY "Build only the tests labelled fast" OFF)

include(cmake/SeekmapOptions.cmake)

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(cmake/SeekmapOpenCV.cmake)
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# Version string baked into the binaries: project version plus git describe
# when the tree is a git checkout.
execute_process(
  COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE SEEKMAP_GIT_DESCRIBE
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SEEKMAP_GIT_DESCRIBE)
  set(SEEKMAP_GIT_DESCRIBE "unknown")
endif()
set(SEEKMAP_VERSION_STRING "${PROJECT_VERSION}+${SEEKMAP_GIT_DESCRIBE}")

if(SEEKMAP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(SEEKMAP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # Only core/pose_graph's Ceres baseline (pose_graph_ceres_benchmark).
  find_package(Ceres REQUIRED)
endif()

add_subdirectory(proto)
add_subdirectory(core/common)
add_subdirectory(core/sensors)
add_subdirectory(core/slam)
add_subdirectory(core/pose_graph)
add_subdirectory(core/mapping)
add_subdirectory(core/rooms)
add_subdirectory(core/vision)
add_subdirectory(core/navgraph)
add_subdirectory(core/navigation)
add_subdirectory(core/search)
add_subdirectory(drivers/interfaces)
add_subdirectory(drivers/replay)
add_subdirectory(drivers/sim)
add_subdirectory(daemon)
add_subdirectory(clients/cli)
add_subdirectory(tools/eval)
if(SEEKMAP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
# The link closures tests/layers_test.sh checks (after every target exists).
include(cmake/SeekmapLayers.cmake)

# Packaging: the unit, sysusers/tmpfiles snippets and the example config
# (docs/systemd.md explains them). With CMAKE_INSTALL_PREFIX=/usr these land
# where systemd looks.
install(FILES systemd/seekmapd.service DESTINATION lib/systemd/system)
install(FILES systemd/seekmapd.sysusers DESTINATION lib/sysusers.d RENAME seekmapd.conf)
install(FILES systemd/seekmapd.tmpfiles DESTINATION lib/tmpfiles.d RENAME seekmapd.conf)
install(FILES systemd/seekmapd.conf.example DESTINATION share/doc/seekmap)
