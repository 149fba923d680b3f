# seekmap_rest_server: the thin REST/JSON adapter of the services
# (cpp-httplib).
add_library(seekmap_rest_server STATIC rest_gateway.cc)
target_include_directories(seekmap_rest_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_rest_server
  PUBLIC seekmap_service seekmap_grpc_server absl::status absl::statusor
  PRIVATE PkgConfig::HTTPLIB absl::strings Threads::Threads seekmap_flags)
