# Integration tests: the real binaries over real sockets.
add_subdirectory(systemd)

# Every RPC has a grpcurl example script, and the scripts' README lists them.
add_test(NAME scripts_coverage_test
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/scripts_coverage_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(scripts_coverage_test PROPERTIES LABELS fast)

# The layer rule (docs/architecture.md) on the sources and the link closures
# CMake writes at configure time; and that the check catches violations.
add_test(NAME layers_test
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/layers_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/layers)
add_test(NAME layers_self_test COMMAND bash ${PROJECT_SOURCE_DIR}/tests/layers_test.sh --self-test)
set_tests_properties(layers_test layers_self_test PROPERTIES LABELS fast)

# The rest are integration tests (not labelled fast).
if(SEEKMAP_FAST_TESTS_ONLY)
  return()
endif()

# Generated code for the tests' own reflection client.
set(refl_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${refl_gen})
get_target_property(grpc_plugin gRPC::grpc_cpp_plugin LOCATION)
set(refl_proto grpc/reflection/v1alpha/reflection.proto)
set(refl_srcs ${refl_gen}/grpc/reflection/v1alpha/reflection.pb.cc
              ${refl_gen}/grpc/reflection/v1alpha/reflection.grpc.pb.cc)
add_custom_command(
  OUTPUT ${refl_srcs}
  COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR}/proto --cpp_out=${refl_gen}
          --grpc_out=${refl_gen} --plugin=protoc-gen-grpc=${grpc_plugin}
          ${CMAKE_CURRENT_SOURCE_DIR}/proto/${refl_proto}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/proto/${refl_proto}
  VERBATIM)

add_library(seekmap_testing STATIC testing/daemon_process.cc ${refl_srcs})
target_include_directories(seekmap_testing SYSTEM PUBLIC ${refl_gen})
target_include_directories(seekmap_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_testing PUBLIC seekmap_proto seekmap_proto_grpc gRPC::grpc++ absl::statusor GTest::gtest
                      PRIVATE seekmap_flags)

# Integration tests need the binaries built first.
seekmap_add_test(NAME daemon_integration_test
  SOURCES integration/daemon_integration_test.cc
  LIBS seekmap_testing seekmap_store PkgConfig::HTTPLIB
  LABELS "integration")
add_dependencies(daemon_integration_test seekmapd)

seekmap_add_test(NAME objects_integration_test
  SOURCES integration/objects_integration_test.cc
  LIBS seekmap_testing seekmap_proto PkgConfig::HTTPLIB seekmap::opencv_imgcodecs
  LABELS "integration")
add_dependencies(objects_integration_test seekmapd)

seekmap_add_test(NAME search_integration_test
  SOURCES integration/search_integration_test.cc
  LIBS seekmap_testing seekmap_proto seekmap_sim PkgConfig::HTTPLIB seekmap::opencv_imgcodecs
  LABELS "integration")
add_dependencies(search_integration_test seekmapd)

seekmap_add_test(NAME notify_test
  SOURCES integration/notify_test.cc
  LIBS seekmap_testing
  LABELS "integration")
add_dependencies(notify_test seekmapd)

# 100 SIGKILL rounds: the slowest test (~25 s); alone: ctest -R Durability.
seekmap_add_test(NAME durability_test
  SOURCES integration/durability_test.cc
  LIBS seekmap_testing SQLite::SQLite3
  LABELS "integration")
add_dependencies(durability_test seekmapd)


# SLAM regression on a prefix of the Intel log (skips without the data).
# Measured 0.0172 m / 0.249 deg (deterministic; was 0.097 m / 0.349 deg
# before hits 0.6, local-pose weights 1e5 and prediction-regularised
# refinement); the bounds catch regressions.
seekmap_add_test(NAME slam_regression_test
  SOURCES integration/slam_regression_test.cc
  LIBS seekmap_testing
  LABELS "integration")
target_compile_definitions(slam_regression_test PRIVATE
  SLAM_PREFIX_MAX_TRANSLATIONAL_M=0.022 SLAM_PREFIX_MAX_ROTATIONAL_DEG=0.32)
add_dependencies(slam_regression_test seekmap-eval)
