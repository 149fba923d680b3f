# seekmap_search: where the robot looks for objects (stops over the graph,
# views per stop) and where the objects are (triangulation). Pure library.
add_library(seekmap_search STATIC
  search_plan.cc
  triangulate.cc)
target_include_directories(seekmap_search PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_search
  PUBLIC seekmap_navgraph Eigen3::Eigen absl::status absl::statusor
  PRIVATE absl::flat_hash_set absl::strings absl::str_format seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME search_test
    SOURCES
      search_plan_test.cc
      triangulate_test.cc
    LIBS seekmap_search)
endif()
