# seekmap_replay: a CARMEN log (regular file or FIFO) replayed as a laser and
# a base that share one sensor stream, paced by the log's timestamps.
add_library(seekmap_replay STATIC
  carmen_replay.cc
  replay_devices.cc)
target_include_directories(seekmap_replay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_replay
  PUBLIC seekmap_device_interfaces seekmap_sensors absl::status absl::statusor
  PRIVATE absl::strings absl::str_format absl::synchronization seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME carmen_replay_test
    SOURCES carmen_replay_test.cc replay_devices_test.cc
    LIBS seekmap_replay seekmap_device_conformance absl::strings Threads::Threads)
endif()
