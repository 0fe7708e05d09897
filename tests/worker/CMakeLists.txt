wingman_add_test(worker_tests
  SOURCES env_test.cpp batch_test.cpp
  LIBS wingman_worker
  LABELS unit)
wingman_add_test(worker_baseline_tests
  SOURCES baseline_test.cpp
  LIBS wingman_worker
  LABELS integration
  TIMEOUT 600)
