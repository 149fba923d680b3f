# seekmap_common: what every layer shares: invariant checks and status macros
# (check.h, status_macros.h), the planar rigid transform (rigid2.h), the id
# template (ids.h), the append-only log with lock-free prefix views
# (append_only_log.h), name validation and the process heap policy that mains
# set.
add_library(seekmap_common STATIC
  check.cc
  heap_policy.cc
  names.cc)
target_include_directories(seekmap_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_common PUBLIC absl::status absl::statusor absl::strings Eigen3::Eigen
                      PRIVATE seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME names_test SOURCES names_test.cc LIBS seekmap_common)
  seekmap_add_test(NAME append_only_log_test SOURCES append_only_log_test.cc
    LIBS seekmap_common Threads::Threads)
  seekmap_add_test(NAME heap_policy_test SOURCES heap_policy_test.cc LIBS seekmap_common)
endif()
