# seekmap_eval_lib: the subcommands of seekmap-eval (offline evaluation and
# benchmarks), one file per subcommand, each an `int RunXxx(int argc, char**
# argv)`; seekmap-eval: main.cc dispatching to them by name. The executable
# lands in build/bin/seekmap-eval (outside tooling relies on that path).
add_library(seekmap_eval_lib STATIC
  detect_command.cc
  ko8_command.cc
  latency_stats.cc
  load_command.cc
  localization_judge.cc
  localize_command.cc
  relations_command.cc
  relations_metric.cc
  rooms_command.cc
  rooms_score_command.cc
  search_command.cc
  slam_command.cc
  spawned_daemon.cc)
target_include_directories(seekmap_eval_lib PUBLIC ${PROJECT_SOURCE_DIR})
# The runtime and the conversions, never the servers: the load command is a
# gRPC client (seekmap_proto_grpc), tests/layers_test.sh checks the link.
target_link_libraries(seekmap_eval_lib
  PUBLIC seekmap_common seekmap_proto seekmap_proto_grpc gRPC::grpc++ Eigen3::Eigen absl::status
         absl::statusor
  PRIVATE seekmap_runtime seekmap_convert seekmap_mapping seekmap_replay absl::strings
          absl::str_format Threads::Threads seekmap_flags)
target_link_libraries(seekmap_eval_lib PRIVATE seekmap_rooms seekmap_vision seekmap_eval_baselines
                                               seekmap::opencv_imgcodecs)
target_link_libraries(seekmap_eval_lib PUBLIC seekmap_navgraph seekmap::opencv_core PRIVATE seekmap_sim)

add_executable(seekmap-eval main.cc)
target_link_libraries(seekmap-eval PRIVATE seekmap_eval_lib seekmap_common seekmap_flags)
install(TARGETS seekmap-eval RUNTIME DESTINATION bin)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME latency_stats_test SOURCES latency_stats_test.cc LIBS seekmap_eval_lib)
  seekmap_add_test(NAME localization_judge_test SOURCES localization_judge_test.cc
    LIBS seekmap_eval_lib absl::str_format)
  seekmap_add_test(NAME relations_metric_test SOURCES relations_metric_test.cc LIBS seekmap_eval_lib)
  # Real data (IPA floor plans), a few seconds: label eval.
  seekmap_add_test(NAME rooms_eval_test SOURCES rooms_eval_test.cc
    LIBS seekmap_eval_lib seekmap_rooms seekmap::opencv_imgcodecs LABELS eval)
  # RFCH on the first 10 KO8 scenes per object (real data; skips loudly
  # when absent). Label "eval": a few seconds in Release.
  seekmap_add_test(NAME ko8_eval_test SOURCES ko8_eval_test.cc LIBS seekmap_eval_lib
    LABELS eval)
endif()

# seekmap_eval_baselines: stock OpenCV detectors (hue-saturation
# back-projection, SIFT + homography, multi-scale template matching) that the
# detect command compares the RFCH detector with.
add_library(seekmap_eval_baselines STATIC baselines.cc)
target_include_directories(seekmap_eval_baselines PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_eval_baselines
  PUBLIC seekmap::opencv_core absl::status absl::statusor
  PRIVATE seekmap::opencv_imgproc seekmap::opencv_features2d seekmap::opencv_calib3d
          absl::strings seekmap_flags)
if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME baselines_test SOURCES baselines_test.cc
    LIBS seekmap_eval_baselines seekmap::opencv_imgproc)
endif()
