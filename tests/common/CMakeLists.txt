wingman_add_test(common_tests
  SOURCES config_test.cpp run_dir_test.cpp tensorboard_test.cpp metrics_csv_test.cpp
  LIBS wingman_common
  LABELS unit)

# A tiny `wingman train` run's TensorBoard event file, read with TensorBoard's own .proto files
# (tests/data/tensorboard/) compiled by protoc at test time, against its metrics.jsonl; and
# `wingman export --csv` on the same run. Debian's python3 is named by path: python3-protobuf
# installs there, not into another python3 that may come first on PATH.
find_program(WINGMAN_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(WINGMAN_DEBIAN_PYTHON3)
  add_test(NAME tensorboard_events
    COMMAND ${WINGMAN_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/tensorboard_events_test.py
            --wingman ${WINGMAN_BINARY} --protos ${WINGMAN_TEST_DATA}/tensorboard)
  set_tests_properties(tensorboard_events PROPERTIES LABELS "integration" TIMEOUT 180)
endif()
