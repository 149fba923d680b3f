# seekmap_config: seekmapd's configuration (seekmap.v1.DaemonConfig, text
# format): parsing, validation with file, line and field, defaults, the
# components' option blocks, and the factory that makes the configured
# source's devices and tasks.
add_library(seekmap_config STATIC
  config.cc
  source_factory.cc)
target_include_directories(seekmap_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seekmap_config
  PUBLIC seekmap_proto seekmap_runtime seekmap_device_interfaces absl::status absl::statusor
  PRIVATE seekmap_convert seekmap_replay seekmap_sim absl::strings seekmap_flags)

if(SEEKMAP_BUILD_TESTS)
  seekmap_add_test(NAME config_test SOURCES config_test.cc source_factory_test.cc
    LIBS seekmap_config)
endif()
