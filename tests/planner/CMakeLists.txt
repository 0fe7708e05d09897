wingman_add_test(planner_tests
  SOURCES fast_marching_test.cpp edt_test.cpp maps_test.cpp fm2_test.cpp fm2_golden_test.cpp smoother_test.cpp scenario_test.cpp plan_command_test.cpp
  LIBS wingman_planner
  LABELS unit)
target_compile_definitions(planner_tests PRIVATE WINGMAN_TEST_MAPS="${WINGMAN_TEST_DATA}/maps")

wingman_add_test(planner_cli_tests
  SOURCES cmd_plan_test.cpp
  LIBS wingman_common
  LABELS unit)
target_compile_definitions(planner_cli_tests PRIVATE WINGMAN_TEST_MAPS="${WINGMAN_TEST_DATA}/maps"
                                                     WINGMAN_BINARY="$<TARGET_FILE:wingman>")
add_dependencies(planner_cli_tests wingman)

# The default 1000 held-out starts for seed 2 (about 10 s: the FM² waves of the default set).
wingman_add_test(planner_default_set_tests
  SOURCES scenario_default_set_test.cpp
  LIBS wingman_planner
  LABELS integration)
