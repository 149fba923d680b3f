# Packaging check for systemd/seekmapd.{service,sysusers,tmpfiles}: verify,
# sysusers/tmpfiles in a scratch root, `systemd-analyze security` <= 3.0.
# Needs systemd-analyze, systemd-sysusers and systemd-tmpfiles (systemd >= 252)
# but not systemd as PID 1. The binary path is only used for the verify run;
# before the daemon target exists the script falls back to /bin/true.
if(TARGET seekmapd)
  set(_seekmapd_path $<TARGET_FILE:seekmapd>)
else()
  set(_seekmapd_path ${CMAKE_BINARY_DIR}/bin/seekmapd)
endif()
add_test(NAME systemd_unit
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/systemd_unit_test.sh ${_seekmapd_path}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(systemd_unit PROPERTIES LABELS "fast")
