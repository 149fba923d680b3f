# seekmap_proto: generated C++ messages of the public API (seekmap.v1), the
# daemon's configuration, options and storage formats, and the standard gRPC
# health service: protobuf only, for every layer that maps protos.
# seekmap_proto_grpc: the gRPC service stubs of the same files, for the
# servers and clients only (the runtime and the tools never link it).
set(SEEKMAP_PROTOS
  seekmap/v1/common.proto
  seekmap/v1/robot_service.proto
  seekmap/v1/room_service.proto
  seekmap/v1/object_service.proto
  seekmap/v1/map_service.proto
  seekmap/v1/search_service.proto
  seekmap/v1/daemon_config.proto
  seekmap/v1/options.proto
  seekmap/v1/mapping_state.proto
  seekmap/v1/object_model.proto
  grpc/health/v1/health.proto)
set(SEEKMAP_GRPC_PROTOS
  seekmap/v1/robot_service.proto
  seekmap/v1/room_service.proto
  seekmap/v1/object_service.proto
  seekmap/v1/map_service.proto
  seekmap/v1/search_service.proto
  grpc/health/v1/health.proto)

set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${gen_dir})
get_target_property(grpc_plugin gRPC::grpc_cpp_plugin LOCATION)
set(gen_srcs)
set(grpc_srcs)
foreach(proto ${SEEKMAP_PROTOS})
  string(REGEX REPLACE "\\.proto$" "" stem ${proto})
  set(outs ${gen_dir}/${stem}.pb.cc ${gen_dir}/${stem}.pb.h)
  set(plugin_args)
  if(proto IN_LIST SEEKMAP_GRPC_PROTOS)
    list(APPEND outs ${gen_dir}/${stem}.grpc.pb.cc ${gen_dir}/${stem}.grpc.pb.h)
    set(plugin_args --grpc_out=${gen_dir} --plugin=protoc-gen-grpc=${grpc_plugin})
    list(APPEND grpc_srcs ${gen_dir}/${stem}.grpc.pb.cc ${gen_dir}/${stem}.grpc.pb.h)
  endif()
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR} --cpp_out=${gen_dir} ${plugin_args}
            ${CMAKE_CURRENT_SOURCE_DIR}/${proto}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${proto} protobuf::protoc
    COMMENT "protoc ${proto}"
    VERBATIM)
  list(APPEND gen_srcs ${gen_dir}/${stem}.pb.cc ${gen_dir}/${stem}.pb.h)
endforeach()

add_library(seekmap_proto STATIC ${gen_srcs})
target_include_directories(seekmap_proto SYSTEM PUBLIC ${gen_dir})
target_link_libraries(seekmap_proto PUBLIC protobuf::libprotobuf)

add_library(seekmap_proto_grpc STATIC ${grpc_srcs})
target_link_libraries(seekmap_proto_grpc PUBLIC seekmap_proto gRPC::grpc++)
