# seekmap_service: the API layer. One class per seekmap.v1 service, taking
# and returning the API's messages with absl::Status; request validation in
# one place (validate.h); the conversions are daemon/convert's. No transport.
add_library(seekmap_service STATIC
  map_service.cc
  object_service.cc
  robot_service.cc
  room_service.cc
  search_service.cc
  validate.cc)
target_include_directories(seekmap_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_service
  PUBLIC seekmap_proto seekmap_runtime seekmap_store absl::status absl::statusor
         absl::synchronization
  PRIVATE seekmap_convert seekmap_common seekmap::opencv_imgcodecs absl::strings seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  # The service layer against a real SQLite store and a real Mapper whose
  # loop the test drives (timeouts and failures of LoadMap/NewMap).
  seekmap_add_test(NAME service_test SOURCES map_service_test.cc search_service_test.cc validate_test.cc
    LIBS seekmap_service seekmap_convert SQLite::SQLite3)
endif()
