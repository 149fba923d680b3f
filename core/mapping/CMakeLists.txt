# seekmap_mapping: graph SLAM = local SLAM (core/slam) + loop closure and
# pose-graph optimisation (core/pose_graph). Pure: the caller provides the
# serial worker that runs the global work.
add_library(seekmap_mapping STATIC
  map_builder.cc)
target_include_directories(seekmap_mapping PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_mapping
  PUBLIC seekmap_slam seekmap_pose_graph seekmap_sensors absl::status absl::statusor
         absl::synchronization Eigen3::Eigen
  PRIVATE absl::strings seekmap_flags)
