# seekmap_grpc_server: the thin gRPC adapters of the services and the server
# (reflection, grpc.health.v1).
add_library(seekmap_grpc_server STATIC
  grpc_server.cc
  grpc_services.cc)
target_include_directories(seekmap_grpc_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_grpc_server
  PUBLIC seekmap_service seekmap_proto_grpc gRPC::grpc++ absl::status absl::statusor
  PRIVATE gRPC::grpc++_reflection absl::strings seekmap_flags)
