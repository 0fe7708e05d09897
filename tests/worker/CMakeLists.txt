wingman_add_test(worker_tests
  SOURCES env_test.cpp batch_test.cpp scenario_file_test.cpp variation_test.cpp oracle_test.cpp
          lookahead_test.cpp
  LIBS wingman_worker
  LABELS unit)
wingman_add_test(worker_baseline_tests
  SOURCES baseline_test.cpp
  LIBS wingman_worker
  LABELS integration
  TIMEOUT 600)
wingman_add_test(worker_play_cli_tests
  SOURCES cmd_play_test.cpp
  LIBS wingman_common
  LABELS integration)
target_compile_definitions(worker_play_cli_tests PRIVATE WINGMAN_BINARY="$<TARGET_FILE:wingman>")
add_dependencies(worker_play_cli_tests wingman)
