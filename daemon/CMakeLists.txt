# seekmap_daemon: the daemon's parts (configuration, real-time loops, API
# handlers, gRPC services, REST mirror, systemd notification); seekmapd is
# main.cc on top of it.
add_subdirectory(store)

add_library(seekmap_daemon STATIC
  api.cc
  config.cc
  daemon.cc
  grpc_services.cc
  log.cc
  map_products.cc
  mapping.cc
  notifier.cc
  object_pipeline.cc
  periodic_loop.cc
  rest_gateway.cc
  sensor_intake.cc)
target_include_directories(seekmap_daemon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_daemon
  PUBLIC seekmap_proto seekmap_store seekmap_sensors seekmap_common seekmap_replay seekmap_sim seekmap_mapping
         seekmap_vision seekmap_vision_extra seekmap_navgraph
         gRPC::grpc++ absl::status absl::statusor absl::synchronization
  PRIVATE seekmap::opencv_imgcodecs gRPC::grpc++_reflection PkgConfig::SYSTEMD PkgConfig::HTTPLIB absl::strings
          Threads::Threads seekmap_flags)

add_executable(seekmapd main.cc)
target_compile_definitions(seekmapd PRIVATE SEEKMAP_VERSION="${SEEKMAP_VERSION_STRING}")
target_link_libraries(seekmapd PRIVATE seekmap_daemon seekmap_flags)
install(TARGETS seekmapd RUNTIME DESTINATION bin)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME config_test SOURCES config_test.cc LIBS seekmap_daemon)
  seekmap_add_test(NAME periodic_loop_test SOURCES periodic_loop_test.cc LIBS seekmap_daemon)
  seekmap_add_test(NAME mapping_test SOURCES mapping_test.cc LIBS seekmap_daemon)
  seekmap_add_test(NAME map_products_test SOURCES map_products_test.cc LIBS seekmap_daemon)
  seekmap_add_test(NAME object_pipeline_test SOURCES object_pipeline_test.cc LIBS seekmap_daemon)
endif()
