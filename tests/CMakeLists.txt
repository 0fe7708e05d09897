# GoogleTest suites mirror the source folders. Labels: unit, dds, integration, browser, slow.
#
# wingman_add_test(NAME SOURCES a.cpp b.cpp LIBS lib... LABELS unit ... [TIMEOUT s])
# One executable per folder suite; every TEST becomes its own ctest entry via gtest_discover_tests.
function(wingman_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
endfunction()

set(WINGMAN_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(WINGMAN_BINARY $<TARGET_FILE:wingman>)

foreach(dir common planner worker learner transport launch app dashboard report reliability browser security fuzz python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
