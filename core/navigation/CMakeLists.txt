# seekmap_navigation: paths over the navigation graph (A*), the free-space
# test on an occupancy grid, and the path follower's control. Pure library.
add_library(seekmap_navigation STATIC
  path_follower.cc
  path_planner.cc)
target_include_directories(seekmap_navigation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_navigation
  PUBLIC seekmap_navgraph seekmap_mapping seekmap_sensors absl::status absl::statusor
  PRIVATE seekmap::opencv_imgproc absl::strings absl::str_format seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME navigation_test
    SOURCES
      path_follower_test.cc
      path_planner_test.cc
    LIBS seekmap_navigation)
endif()
