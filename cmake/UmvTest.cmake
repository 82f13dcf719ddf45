# umv_add_test(NAME SOURCES a.cc b.cc LIBS lib1 lib2 [LABELS slow] [TIMEOUT seconds])
# One GoogleTest executable registered as one CTest test, run from the source tree so that
# tests can read shipped data files (umv_model/params/, stunts/, configs/).
include(GoogleTest)
function(umv_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  umv_set_warnings(${name})
  add_test(NAME ${name} COMMAND ${name} --gtest_color=no)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  set_tests_properties(${name} PROPERTIES
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    TIMEOUT ${ARG_TIMEOUT}
    LABELS "${labels}"
    ENVIRONMENT "UMV_BINARY=$<TARGET_FILE:umv>")
endfunction()
