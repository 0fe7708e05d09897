wingman_add_test(common_tests
  SOURCES config_test.cpp run_dir_test.cpp
  LIBS wingman_common
  LABELS unit)
