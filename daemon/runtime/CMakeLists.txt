# seekmap_runtime: seekmapd's runtime without transports: the real-time loops
# and their owners (sensor intake, the Mapper, tasks), queues, snapshots,
# workers, map products, the object pipeline and the Runtime that wires them
# to a DeviceSet. No gRPC, no HTTP, no SQLite (tests/layers_test.sh checks).
# tools/eval links this, not the servers.
add_library(seekmap_runtime STATIC
  log.cc
  map_products.cc
  mapper.cc
  object_pipeline.cc
  periodic_loop.cc
  runtime.cc
  sensor_intake.cc
  tasks/navigator.cc
  tasks/search_task.cc)
target_include_directories(seekmap_runtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_runtime
  PUBLIC seekmap_common seekmap_sensors seekmap_mapping seekmap_navgraph seekmap_navigation
         seekmap_search seekmap_vision
         seekmap_vision_extra seekmap_device_interfaces seekmap_sim absl::status absl::statusor
         absl::synchronization Threads::Threads
  PRIVATE seekmap::opencv_imgcodecs absl::strings seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME periodic_loop_test SOURCES periodic_loop_test.cc LIBS seekmap_runtime)
  seekmap_add_test(NAME mapper_test SOURCES mapper_test.cc
    LIBS seekmap_runtime)
  seekmap_add_test(NAME map_products_test SOURCES map_products_test.cc LIBS seekmap_runtime)
  seekmap_add_test(NAME object_pipeline_test SOURCES object_pipeline_test.cc
    LIBS seekmap_runtime seekmap::opencv_imgcodecs)
  seekmap_add_test(NAME runtime_test SOURCES runtime_test.cc
    LIBS seekmap_runtime seekmap::opencv_imgcodecs)
  seekmap_add_test(NAME sim_detection_test SOURCES sim_detection_test.cc
    LIBS seekmap_runtime seekmap::opencv_imgcodecs)
  # A measurement of 2-4 minutes (docs/search.md): label benchmark, which the
  # test command leaves out (run it with ctest -L benchmark).
  seekmap_add_test(NAME candidate_check_sim_test SOURCES candidate_check_sim_test.cc
    LIBS seekmap_runtime seekmap::opencv_imgcodecs LABELS benchmark)
  seekmap_add_test(NAME navigator_sim_test SOURCES navigator_sim_test.cc LIBS seekmap_runtime
    LABELS integration)
  seekmap_add_test(NAME search_sim_test SOURCES search_sim_test.cc
    LIBS seekmap_runtime seekmap::opencv_imgcodecs LABELS integration)
endif()
