# seekmap_vision: RFCH object detection (seed sections 4.1.1 and 4.2):
# descriptors, per-object k-means, cooccurrence histograms and the sliding
# window detector. Pure library: no files; threads only when given a count.
add_library(seekmap_vision STATIC
  descriptors.cc
  kmeans.cc
  multi_set_detector.cc
  parallel_for.cc
  rfch.cc
  rfch_detector.cc
  shape_score.cc)
target_include_directories(seekmap_vision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_vision
  PUBLIC seekmap_common seekmap::opencv_imgproc absl::status absl::statusor
  PRIVATE absl::strings Threads::Threads seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME vision_test
    SOURCES descriptors_test.cc kmeans_test.cc multi_set_detector_test.cc rfch_detector_test.cc
            shape_score_test.cc
    LIBS seekmap_vision)
endif()

if(SEEKMAP_BUILD_BENCHMARKS)
  add_executable(rfch_benchmark rfch_benchmark.cc)
  target_link_libraries(rfch_benchmark PRIVATE seekmap_vision seekmap_common
    seekmap::opencv_imgcodecs benchmark::benchmark seekmap_flags)
  set_target_properties(rfch_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endif()

# --- seekmap_vision_extra: teaching, zoom planning, SIFT verification ---
# Teaching from two views (seed 4.1), zoom planning (seed 4.3) and SIFT
# verification of zoomed views. Separate from seekmap_vision (RFCH detection)
# so that the two can be built and reviewed apart. Pure: no files, no threads.
add_library(seekmap_vision_extra STATIC
  sift_verifier.cc
  teaching.cc
  zoom_planner.cc)
target_include_directories(seekmap_vision_extra PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_vision_extra
  PUBLIC seekmap::opencv_core absl::status absl::statusor
  PRIVATE seekmap::opencv_imgproc seekmap::opencv_features2d seekmap::opencv_calib3d
          absl::strings absl::str_format seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME teaching_test SOURCES teaching_test.cc
    LIBS seekmap_vision_extra seekmap::opencv_imgproc)
  # Composites the KO8 training objects onto the KO8 negatives (800 pairs,
  # 31 s on an idle core, about 2 min on a loaded one); skips loudly without
  # the data.
  seekmap_add_test(NAME teaching_ko8_test SOURCES teaching_ko8_test.cc
    LIBS seekmap_vision_extra seekmap::opencv_imgcodecs LABELS eval)
  seekmap_add_test(NAME sift_ko8_test SOURCES sift_ko8_test.cc
    LIBS seekmap_vision_extra seekmap::opencv_imgcodecs LABELS eval)
  seekmap_add_test(NAME zoom_planner_test SOURCES zoom_planner_test.cc LIBS seekmap_vision_extra)
  seekmap_add_test(NAME sift_verifier_test SOURCES sift_verifier_test.cc
    LIBS seekmap_vision_extra seekmap::opencv_imgproc)
endif()

if(SEEKMAP_BUILD_BENCHMARKS)
  add_executable(teaching_benchmark teaching_benchmark.cc)
  target_link_libraries(teaching_benchmark
    PRIVATE seekmap_vision_extra seekmap::opencv_imgproc benchmark::benchmark seekmap_flags)
  set_target_properties(teaching_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endif()
