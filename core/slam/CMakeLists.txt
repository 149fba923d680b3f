# seekmap_slam: local 2D SLAM (Hess et al. 2016, Sec. IV): range data
# conversion and filtering, probability grids and submaps, real-time
# correlative scan matching (Olson 2009), continuous scan refinement, motion
# filter and the LocalSlam front end. Pure: no files, no threads.
add_library(seekmap_slam STATIC
  fast_correlative_scan_matcher.cc
  line_extractor.cc
  local_slam.cc
  motion_filter.cc
  odometry_buffer.cc
  probability_grid.cc
  range_data.cc
  real_time_correlative_scan_matcher.cc
  scan_refiner.cc
  submap.cc)
target_include_directories(seekmap_slam PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_slam
  PUBLIC seekmap_common seekmap_sensors Eigen3::Eigen absl::status absl::statusor
  PRIVATE absl::strings seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME fast_correlative_scan_matcher_test
    SOURCES fast_correlative_scan_matcher_test.cc LIBS seekmap_slam)
  seekmap_add_test(NAME line_extractor_test SOURCES line_extractor_test.cc LIBS seekmap_slam)
  seekmap_add_test(NAME range_data_test SOURCES range_data_test.cc LIBS seekmap_slam)
  seekmap_add_test(NAME probability_grid_test SOURCES probability_grid_test.cc LIBS seekmap_slam)
  seekmap_add_test(NAME real_time_correlative_scan_matcher_test
    SOURCES real_time_correlative_scan_matcher_test.cc LIBS seekmap_slam)
  seekmap_add_test(NAME scan_refiner_test SOURCES scan_refiner_test.cc LIBS seekmap_slam)
  seekmap_add_test(NAME motion_filter_test SOURCES motion_filter_test.cc LIBS seekmap_slam)
  seekmap_add_test(NAME submap_test SOURCES submap_test.cc LIBS seekmap_slam)
  seekmap_add_test(NAME local_slam_test SOURCES local_slam_test.cc LIBS seekmap_slam)
  # Runs LocalSlam over the first 2000 scans of intel.clf (skips loudly when
  # the data is absent). Label "data": it reads a 30 MB log.
  seekmap_add_test(NAME local_slam_intel_test SOURCES local_slam_intel_test.cc
    LIBS seekmap_slam LABELS data)
endif()

if(SEEKMAP_BUILD_BENCHMARKS)
  add_executable(slam_benchmark real_time_correlative_scan_matcher_benchmark.cc
    fast_correlative_scan_matcher_benchmark.cc)
  target_link_libraries(slam_benchmark PRIVATE seekmap_slam benchmark::benchmark seekmap_flags)
  set_target_properties(slam_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

  # Developer tool, not a product: runs LocalSlam over a whole CARMEN log and
  # reports wall time, real-time factor and the scan-matching-only relations
  # error. Reads files, hence outside the library.
  add_executable(local_slam_dev local_slam_dev_main.cc)
  target_link_libraries(local_slam_dev PRIVATE seekmap_slam absl::strings seekmap_flags)
  set_target_properties(local_slam_dev PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endif()
