# The `wingman` Python package: build/python/wingman/ holds the pure-Python part (copied from
# python/wingman/) and the extension module _core (pybind11), which links the same libraries as
# build/wingman. Use it with PYTHONPATH=build/python and Debian's python3 (the one pybind11 found).
pybind11_add_module(wingman_python MODULE NO_EXTRAS
  module.cpp bind_env.cpp bind_planner.cpp bind_policy.cpp bind_eval.cpp)
target_link_libraries(wingman_python PRIVATE wingman_report wingman_worker wingman_planner
                                             wingman_learner wingman_export wingman_common)
target_include_directories(wingman_python PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(wingman_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/wingman)

# A shared object can only hold position-independent code: the libraries it links are built
# with -fPIC (with -fno-semantic-interposition, so calls inside a library still inline as in
# the executables' -fPIE build).
foreach(lib wingman_common wingman_planner wingman_worker wingman_learner wingman_report wingman_export)
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${lib} PRIVATE -fno-semantic-interposition)
endforeach()

# The pure-Python part, copied at build time so that build/python is the package.
file(GLOB WINGMAN_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wingman/*.py)
set(WINGMAN_PY_OUTPUTS)
foreach(src ${WINGMAN_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  set(out ${CMAKE_BINARY_DIR}/python/wingman/${name})
  add_custom_command(OUTPUT ${out} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${out}
                     DEPENDS ${src} COMMENT "python/wingman/${name}")
  list(APPEND WINGMAN_PY_OUTPUTS ${out})
endforeach()
add_custom_target(wingman_python_files ALL DEPENDS ${WINGMAN_PY_OUTPUTS})
add_dependencies(wingman_python wingman_python_files)
