# Compiler flags shared by every seekmap target, applied through the
# interface library seekmap_flags so that third-party code is untouched.
add_library(seekmap_flags INTERFACE)
target_compile_options(seekmap_flags INTERFACE -Wall -Wextra -Wpedantic)
if(SEEKMAP_WERROR)
  target_compile_options(seekmap_flags INTERFACE -Werror)
endif()
target_compile_definitions(seekmap_flags INTERFACE SEEKMAP_DATA_DEFAULT="${CMAKE_SOURCE_DIR}/../shared/data"
                           SEEKMAP_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}")

if(SEEKMAP_SANITIZE)
  # Applied globally so that every object, tests included, is instrumented.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# seekmap_add_test(NAME name SOURCES ... LIBS ... [LABELS ...])
# One gtest binary, registered per test case with gtest_discover_tests.
# LABELS takes ONE label (a list would be split into bogus property names by
# gtest_discover_tests): "fast" marks tests the sanitizer pass runs too.
function(seekmap_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  set(name ${ARG_NAME})
  if(NOT ARG_LABELS)
    set(ARG_LABELS fast)
  endif()
  if(SEEKMAP_FAST_TESTS_ONLY AND NOT ARG_LABELS STREQUAL "fast")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock seekmap_flags)
  gtest_discover_tests(${name}
    PROPERTIES LABELS "${ARG_LABELS}"
    ENVIRONMENT "SEEKMAP_BIN_DIR=${CMAKE_BINARY_DIR}/bin;SEEKMAP_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    DISCOVERY_TIMEOUT 60)
endfunction()
