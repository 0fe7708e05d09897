# pytest suites of the Python package (build/python/wingman), run with Debian's python3 (the one
# the package is built for; python3-pytest, python3-numpy, python3-torch and python3-onnx install
# there) and PYTHONPATH=build/python. Labels as the C++ suites: unit (seconds), integration, slow.
if(NOT TARGET wingman_python)
  return()
endif()

set(WINGMAN_PYTEST_ENV
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
  "WINGMAN_BINARY=$<TARGET_FILE:wingman>"
  "WINGMAN_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "PYTHONDONTWRITEBYTECODE=1")

# wingman_add_pytest(NAME FILE [MARK EXPR] LABELS ... [TIMEOUT s])
function(wingman_add_pytest name file)
  cmake_parse_arguments(T "" "TIMEOUT;MARK" "LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set(mark)
  if(T_MARK)
    set(mark -m ${T_MARK})
  endif()
  add_test(NAME ${name}
    COMMAND ${WINGMAN_PYTHON3} -m pytest -q -p no:cacheprovider ${mark} ${CMAKE_CURRENT_SOURCE_DIR}/${file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
                       ENVIRONMENT "${WINGMAN_PYTEST_ENV}")
endfunction()

wingman_add_pytest(python_env test_env.py LABELS unit)
wingman_add_pytest(python_planner test_planner.py LABELS unit)
wingman_add_pytest(python_policy_export test_policy_export.py LABELS unit)
wingman_add_pytest(python_evaluate test_evaluate.py LABELS integration TIMEOUT 600)
wingman_add_pytest(python_example test_dqn_example.py MARK "not slow" LABELS integration TIMEOUT 600)
wingman_add_pytest(python_example_learning test_dqn_example.py MARK slow LABELS integration slow TIMEOUT 2400)
