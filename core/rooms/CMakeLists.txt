# seekmap_rooms: room segmentation of occupancy maps and its evaluation
# (precision/recall after Bormann et al., ICRA 2016). Pure: no files, no
# threads; images come in decoded (cv::Mat) from the tools and drivers.
add_library(seekmap_rooms STATIC
  room_labels.cc
  segmentation_metric.cc)
target_include_directories(seekmap_rooms PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_rooms
  PUBLIC seekmap::opencv_core absl::status absl::statusor
  PRIVATE seekmap::opencv_imgproc absl::flat_hash_map absl::str_format seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  # The real-data cases read PNGs: imgcodecs for the test only.
  seekmap_add_test(NAME segmentation_metric_test
    SOURCES segmentation_metric_test.cc
    LIBS seekmap_rooms seekmap::opencv_imgcodecs)
endif()
