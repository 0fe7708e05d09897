# The report: statistics against hand-computed values and rendering on fixture run folders
# (unit); reports from real runs of the `wingman` executable (integration; the compare test runs
# `wingman launch` over DDS on its own domain id, hence also dds).
if(NOT TARGET wingman_report)
  return()
endif()
wingman_add_test(report_tests SOURCES stats_test.cpp report_test.cpp tiers_test.cpp eval_tables_test.cpp
                 eval_command_test.cpp train_command_test.cpp evaluation_test.cpp LIBS wingman_report LABELS unit)
wingman_add_test(report_real_runs_tests SOURCES real_runs_test.cpp LIBS wingman_report
                 LABELS integration dds TIMEOUT 900)
target_compile_definitions(report_real_runs_tests PRIVATE WINGMAN_BINARY="${WINGMAN_BINARY}"
                           WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(report_real_runs_tests wingman)
