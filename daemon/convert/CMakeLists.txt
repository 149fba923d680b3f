# seekmap_convert: every mapping between protos (the API, the stored formats,
# the component options) and the daemon's domain types. Protobuf messages
# only: no gRPC.
add_library(seekmap_convert STATIC
  api.cc
  config.cc
  mapping_state.cc
  object_model.cc
  options.cc)
target_include_directories(seekmap_convert PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_convert
  PUBLIC seekmap_proto seekmap_runtime seekmap_store seekmap_replay seekmap_sim absl::status
         absl::statusor
  PRIVATE absl::strings absl::flat_hash_set seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME convert_test
    SOURCES mapping_state_test.cc object_model_test.cc options_test.cc
    LIBS seekmap_convert seekmap::opencv_imgcodecs)
endif()
