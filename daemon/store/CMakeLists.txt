# seekmap_store: the daemon's SQLite store (WAL, versioned schema).
add_library(seekmap_store STATIC
  store.cc)
target_include_directories(seekmap_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_store
  PUBLIC absl::status absl::statusor absl::synchronization
  PRIVATE seekmap_common SQLite::SQLite3 absl::strings seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME store_test SOURCES store_test.cc LIBS seekmap_store SQLite::SQLite3)
endif()
