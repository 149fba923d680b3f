# seekmapd in layers, one library each, with only the dependencies its layer
# may have (docs/architecture.md; tests/layers_test.sh checks the includes):
#   runtime  loops, owners, queues, map products, objects, tasks (no gRPC,
#            no HTTP, no SQLite)
#   store    the SQLite store
#   convert  every proto <-> domain mapping (protobuf messages only)
#   config   DaemonConfig, component options, the source factory
#   service  the API layer: one class per service, absl::Status
#   grpc     thin gRPC adapters and the server
#   rest     the thin REST/JSON adapter
#   app      seekmapd: wiring, systemd notification, main
add_subdirectory(runtime)
add_subdirectory(store)
add_subdirectory(convert)
add_subdirectory(config)
add_subdirectory(service)
add_subdirectory(grpc)
add_subdirectory(rest)
add_subdirectory(app)
