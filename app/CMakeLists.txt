# build/wingman. Sub-commands are app/cmd_*.cpp; they register themselves, so they are compiled
# into the executable directly (not a static library, whose unused objects the linker would drop).
file(GLOB WINGMAN_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(wingman main.cpp ${WINGMAN_COMMAND_SOURCES})
target_link_libraries(wingman PRIVATE wingman_common CLI11::CLI11)
foreach(lib wingman_planner wingman_worker wingman_learner wingman_transport wingman_dds wingman_launch wingman_launch_dds
            wingman_launch_run wingman_dashboard wingman_dashboard_dds wingman_report wingman_export)
  if(TARGET ${lib})
    target_link_libraries(wingman PRIVATE ${lib})
  endif()
endforeach()
set_target_properties(wingman PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# build/wingman-worker: the worker sub-command alone (app/cmd_worker.cpp), without the planner
# (Ceres, SuiteSparse, ATLAS, OctoMap), the learner and dashboard commands and the libraries only
# they need (cpp-httplib, whose OpenSSL start-up alone maps 3 MB of libcrypto). `wingman worker`
# plans its scenarios and runs this program in its place (app/cmd_worker.cpp): with 32 workers on
# one machine, the worker's memory is what counts (docs/memory.md). --as-needed drops the shared
# libraries of the planner objects it does not link.
add_executable(wingman-worker main.cpp cmd_worker.cpp)
target_link_libraries(wingman-worker PRIVATE wingman_common CLI11::CLI11 wingman_worker
                                             wingman_learner wingman_transport wingman_dds)
target_link_options(wingman-worker PRIVATE -Wl,--as-needed)
target_compile_definitions(wingman-worker PRIVATE WINGMAN_WORKER_ONLY)
set_target_properties(wingman-worker PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_compile_definitions(wingman PRIVATE WINGMAN_WORKER_PROGRAM="wingman-worker")
add_dependencies(wingman wingman-worker)
