# seekmap_vision: RFCH object detection (seed sections 4.1.1 and 4.2):
# descriptors, per-object k-means, cooccurrence histograms and the sliding
# window detector. Pure library: no files; threads only when given a count.
add_library(seekmap_vision STATIC
  descriptors.cc
  kmeans.cc
  rfch.cc
  rfch_detector.cc)
target_include_directories(seekmap_vision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_vision
  PUBLIC seekmap::opencv_imgproc absl::status absl::statusor
  PRIVATE absl::strings Threads::Threads seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME vision_test
    SOURCES descriptors_test.cc kmeans_test.cc rfch_detector_test.cc
    LIBS seekmap_vision)
endif()

if(SEEKMAP_BUILD_BENCHMARKS)
  add_executable(rfch_benchmark rfch_benchmark.cc)
  target_link_libraries(rfch_benchmark PRIVATE seekmap_vision seekmap::opencv_imgcodecs benchmark::benchmark
    seekmap_flags)
  set_target_properties(rfch_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endif()
