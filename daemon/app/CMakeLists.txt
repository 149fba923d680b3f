# seekmapd: the daemon: the layers wired together, systemd notification and
# the signal loop.
add_library(seekmap_app STATIC
  daemon.cc
  notifier.cc)
target_include_directories(seekmap_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_app
  PUBLIC seekmap_runtime seekmap_service seekmap_grpc_server seekmap_rest_server seekmap_store
         seekmap_proto absl::status absl::statusor
  PRIVATE seekmap_config seekmap_convert PkgConfig::SYSTEMD absl::strings seekmap_flags)

add_executable(seekmapd main.cc)
target_compile_definitions(seekmapd PRIVATE SEEKMAP_VERSION="${SEEKMAP_VERSION_STRING}")
target_link_libraries(seekmapd PRIVATE seekmap_app seekmap_config seekmap_common seekmap_flags)
install(TARGETS seekmapd RUNTIME DESTINATION bin)
