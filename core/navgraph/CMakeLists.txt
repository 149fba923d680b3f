# seekmap_navgraph: navigation graph, doors and rooms from the robot's motion.
# Pure library: no files, no threads.
add_library(seekmap_navgraph STATIC
  door_detector.cc
  grid_doorways.cc
  nav_graph.cc
  nav_graph_builder.cc
  room_areas.cc
  room_partition.cc
  segment_rooms.cc
  wall_frame.cc
  wall_gaps.cc
  wall_layout.cc)
target_include_directories(seekmap_navgraph PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_navgraph
  PUBLIC seekmap_common seekmap_sensors Eigen3::Eigen absl::status absl::statusor absl::flat_hash_map
  PRIVATE seekmap::opencv_imgproc absl::flat_hash_set absl::strings absl::str_format seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME navgraph_test
    SOURCES
      door_detector_test.cc
      nav_graph_test.cc
      room_areas_test.cc
      room_partition_test.cc
      segment_rooms_test.cc
      wall_frame_test.cc
      wall_gaps_test.cc
      wall_layout_test.cc
    LIBS seekmap_navgraph)
endif()
