# seekmap_pose_graph: 2D pose-graph optimization (Sparse Pose Adjustment,
# Konolige et al. 2010) on Eigen's sparse LDLT. Pure: no I/O, no threads.
add_library(seekmap_pose_graph STATIC
  pose_graph_optimizer.cc)
target_include_directories(seekmap_pose_graph PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_pose_graph
  PUBLIC seekmap_common Eigen3::Eigen
  PRIVATE absl::str_format seekmap_flags)

# Seeded synthetic graphs and the g2o reader (real SLAM graphs from files),
# shared by the tests and the benchmarks. Not pure: it reads files.
if(SEEKMAP_BUILD_TESTS OR SEEKMAP_BUILD_BENCHMARKS)
  add_library(seekmap_pose_graph_testing STATIC
    testing/synthetic_graph.cc
    testing/g2o_graph.cc)
  target_link_libraries(seekmap_pose_graph_testing
    PUBLIC seekmap_pose_graph absl::status absl::statusor
    PRIVATE absl::strings seekmap_flags)
endif()

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME pose_graph_optimizer_test
    SOURCES pose_graph_optimizer_test.cc
    LIBS seekmap_pose_graph seekmap_pose_graph_testing)
  seekmap_add_test(NAME g2o_graph_test
    SOURCES testing/g2o_graph_test.cc
    LIBS seekmap_pose_graph_testing)
endif()

if(SEEKMAP_BUILD_BENCHMARKS)
  add_executable(pose_graph_benchmark pose_graph_benchmark.cc)
  set_target_properties(pose_graph_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  target_link_libraries(pose_graph_benchmark
    PRIVATE seekmap_pose_graph seekmap_pose_graph_testing benchmark::benchmark seekmap_flags)

  # The same problem solved with Ceres Solver (the baseline of
  # pose_graph_ceres_benchmark); Ceres is found by the top-level
  # CMakeLists.txt only when benchmarks are built.
  add_library(seekmap_pose_graph_ceres STATIC testing/ceres_pose_graph.cc)
  target_link_libraries(seekmap_pose_graph_ceres
    PUBLIC seekmap_pose_graph Ceres::ceres
    PRIVATE absl::strings seekmap_flags)
  add_executable(pose_graph_ceres_benchmark pose_graph_ceres_benchmark.cc)
  set_target_properties(pose_graph_ceres_benchmark PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  target_link_libraries(pose_graph_ceres_benchmark
    PRIVATE seekmap_pose_graph seekmap_pose_graph_testing seekmap_pose_graph_ceres
            benchmark::benchmark seekmap_flags)
endif()
