# seekmap_sensors: sensor message types and the
# CARMEN log line parser (pure: no files, no threads).
add_library(seekmap_sensors STATIC
  carmen_parser.cc)
target_include_directories(seekmap_sensors PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_sensors
  PUBLIC absl::status absl::statusor
  PRIVATE absl::strings seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME carmen_parser_test
    SOURCES carmen_parser_test.cc
    LIBS seekmap_sensors absl::strings)
endif()
