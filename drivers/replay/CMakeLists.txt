# seekmap_replay: replays a CARMEN log (regular file or FIFO) as a sensor
# source, paced by the log's timestamps.
add_library(seekmap_replay STATIC
  carmen_replay_source.cc)
target_include_directories(seekmap_replay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_replay
  PUBLIC seekmap_sensors absl::status absl::statusor
  PRIVATE absl::strings absl::str_format seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME carmen_replay_source_test
    SOURCES carmen_replay_source_test.cc
    LIBS seekmap_replay absl::strings Threads::Threads)
endif()
