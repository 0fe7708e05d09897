# The dashboard's browser test (label browser): a short real `wingman launch` run (2 workers, a DDS
# domain of its own, 100..159) with the dashboard it starts, then a short `wingman train` run with a
# test tier replayed by `wingman dashboard`, Debian's chromium driven headless by
# playwright-core (deploy/lib.sh: chromium, nodejs; ensure_node_modules installs playwright-core).
# Output (screenshot, logs): build/tests/browser/dashboard_browser/.
find_program(WINGMAN_NODE node)
if(NOT WINGMAN_NODE)
  set(WINGMAN_NODE node)  # the test then fails and says so; deploy/lib.sh installs nodejs
endif()
add_test(NAME dashboard_browser
  COMMAND ${WINGMAN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.mjs
          --wingman ${WINGMAN_BINARY} --out ${CMAKE_CURRENT_BINARY_DIR}/dashboard_browser
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
# A training run with several processes: not alongside other heavy tests on a small machine.
set_tests_properties(dashboard_browser PROPERTIES LABELS "browser" TIMEOUT 600 RUN_SERIAL TRUE)
