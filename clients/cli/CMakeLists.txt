# seekmap_cli: the commands of the seekmap command-line client, as a library
# so tests can drive them against an in-process fake server; seekmap: the
# executable (argument parsing in cli_app.cc, process glue in main.cc).
add_library(seekmap_cli STATIC
  cli_app.cc
  cli_commands.cc
  cli_format.cc)
target_include_directories(seekmap_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_cli
  PUBLIC seekmap_proto seekmap_proto_grpc gRPC::grpc++
  PRIVATE seekmap_common seekmap_flags)

add_executable(seekmap main.cc)
target_compile_definitions(seekmap PRIVATE SEEKMAP_VERSION_STRING="${SEEKMAP_VERSION_STRING}")
target_link_libraries(seekmap
  PRIVATE seekmap_cli seekmap_proto_grpc gRPC::grpc++ seekmap_flags)
install(TARGETS seekmap RUNTIME DESTINATION bin)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME cli_commands_test SOURCES cli_commands_test.cc LIBS seekmap_cli)
endif()
