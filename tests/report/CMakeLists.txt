# The report: statistics against hand-computed values and rendering on fixture run folders
# (unit); a report from two tiny real training runs (integration).
if(NOT TARGET wingman_report)
  return()
endif()
wingman_add_test(report_tests SOURCES stats_test.cpp report_test.cpp LIBS wingman_report LABELS unit)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/real_runs_test.cpp)
  wingman_add_test(report_real_runs_tests SOURCES real_runs_test.cpp LIBS wingman_report
                   LABELS integration TIMEOUT 900)
  target_compile_definitions(report_real_runs_tests PRIVATE WINGMAN_BINARY="${WINGMAN_BINARY}")
  add_dependencies(report_real_runs_tests wingman)
endif()
