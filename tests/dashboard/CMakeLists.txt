wingman_add_test(dashboard_test
  SOURCES run_model_test.cpp prometheus_test.cpp sse_test.cpp run_folder_test.cpp server_test.cpp
          world_test.cpp
          prometheus_parse.cpp
  LIBS wingman_dashboard PkgConfig::HTTPLIB
  LABELS unit)
target_compile_definitions(dashboard_test PRIVATE
  WINGMAN_DASHBOARD_FIXTURE="${CMAKE_CURRENT_SOURCE_DIR}/data/run-fixture")

