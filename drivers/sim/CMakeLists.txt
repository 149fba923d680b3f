# seekmap_sim: a simulated robot (2D occupancy world, differential drive with
# noisy odometry, SICK-LMS200-like laser, a pan-tilt-zoom unit and a camera)
# as devices behind the device interfaces, and its driver, the coverage tour.
add_library(seekmap_sim STATIC
  camera_renderer.cc
  coverage_tour.cc
  explorer.cc
  laser_sim.cc
  object_views.cc
  sim_robot.cc
  simulator.cc
  world.cc)
target_include_directories(seekmap_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_sim
  PUBLIC seekmap_common seekmap_device_interfaces seekmap_sensors Eigen3::Eigen
         seekmap::opencv_imgcodecs seekmap::opencv_calib3d absl::status absl::statusor absl::synchronization
  PRIVATE absl::strings absl::str_format seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME sim_test
    SOURCES
      world_test.cc
      camera_renderer_test.cc
      sim_robot_test.cc
      laser_sim_test.cc
      explorer_test.cc
      simulator_test.cc
      sim_devices_test.cc
    LIBS seekmap_sim seekmap_device_conformance seekmap::opencv_imgcodecs absl::strings
         absl::str_format)
endif()
