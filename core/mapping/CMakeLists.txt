# seekmap_mapping: graph SLAM = local SLAM (core/slam) + loop closure and
# pose-graph optimisation (core/pose_graph), plus occupancy-grid rendering
# and the ROS map_server format. Pure but for WriteMapServer/ReadMapServer
# (thin file wrappers); the caller provides the serial worker that runs the
# global work.
add_library(seekmap_mapping STATIC
  localizer.cc
  loop_closure_verification.cc
  map_builder.cc
  map_consistency.cc
  map_server.cc
  occupancy_grid.cc)
target_include_directories(seekmap_mapping PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_mapping
  PUBLIC seekmap_slam seekmap_pose_graph seekmap_sensors absl::status absl::statusor
         absl::synchronization Eigen3::Eigen
  PRIVATE absl::strings absl::str_format seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME localizer_test SOURCES localizer_test.cc LIBS seekmap_mapping)
  seekmap_add_test(NAME loop_closure_verification_test SOURCES loop_closure_verification_test.cc
                   LIBS seekmap_mapping)
  seekmap_add_test(NAME map_builder_test SOURCES map_builder_test.cc LIBS seekmap_mapping)
  seekmap_add_test(NAME map_consistency_test SOURCES map_consistency_test.cc LIBS seekmap_mapping)
  seekmap_add_test(NAME map_server_test SOURCES map_server_test.cc LIBS seekmap_mapping)
  seekmap_add_test(NAME occupancy_grid_test SOURCES occupancy_grid_test.cc LIBS seekmap_mapping)
endif()
