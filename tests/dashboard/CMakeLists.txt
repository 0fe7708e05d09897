wingman_add_test(dashboard_test
  SOURCES run_model_test.cpp prometheus_test.cpp sse_test.cpp run_folder_test.cpp server_test.cpp
          world_test.cpp dashboard_run_test.cpp
          prometheus_parse.cpp
  LIBS wingman_dashboard PkgConfig::HTTPLIB
  LABELS unit)
target_compile_definitions(dashboard_test PRIVATE
  WINGMAN_DASHBOARD_FIXTURE="${CMAKE_CURRENT_SOURCE_DIR}/data/run-fixture")


# A real Prometheus (Debian's prometheus, deploy/lib.sh) scrapes the dashboard's /metrics on a copy
# of the fixture run; the test asks Prometheus' HTTP API for the figures (label integration).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME dashboard_prometheus_scrape
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/prometheus_scrape_test.py
            --wingman ${WINGMAN_BINARY} --fixture ${CMAKE_CURRENT_SOURCE_DIR}/data/run-fixture)
  set_tests_properties(dashboard_prometheus_scrape PROPERTIES LABELS "integration" TIMEOUT 180)
endif()
