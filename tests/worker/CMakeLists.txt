if(NOT TARGET wingman_worker)
  return()
endif()
wingman_add_test(worker_tests
  SOURCES env_test.cpp batch_test.cpp
  LIBS wingman_worker
  LABELS unit)
