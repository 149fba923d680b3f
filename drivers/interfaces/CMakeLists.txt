# seekmap_device_interfaces: the device interfaces every driver, emulator and
# the simulator implement (laser scanner, mobile base, pan-tilt-zoom unit,
# camera; lifecycle and health; sensor streams), the DeviceSet a source is
# made of, and (testing/) the typed conformance suites each implementation's
# tests instantiate.
add_library(seekmap_device_interfaces STATIC interfaces.cc)
target_include_directories(seekmap_device_interfaces PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_device_interfaces
  PUBLIC seekmap_sensors seekmap::opencv_core absl::status absl::synchronization
  PRIVATE absl::strings seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  # Header-only: the typed suites (testing/conformance.h) for the drivers'
  # tests to instantiate.
  add_library(seekmap_device_conformance INTERFACE)
  target_link_libraries(seekmap_device_conformance
    INTERFACE seekmap_device_interfaces GTest::gtest GTest::gmock)
  seekmap_add_test(NAME device_interfaces_test SOURCES device_interfaces_test.cc
    LIBS seekmap_device_interfaces)
endif()
