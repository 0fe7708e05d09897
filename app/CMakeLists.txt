# build/wingman. Sub-commands are app/cmd_*.cpp; they register themselves, so they are compiled
# into the executable directly (not a static library, whose unused objects the linker would drop).
file(GLOB WINGMAN_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(wingman main.cpp ${WINGMAN_COMMAND_SOURCES})
target_link_libraries(wingman PRIVATE wingman_common CLI11::CLI11)
foreach(lib wingman_planner wingman_worker wingman_learner wingman_transport wingman_dds wingman_dashboard wingman_dashboard_dds wingman_report)
  if(TARGET ${lib})
    target_link_libraries(wingman PRIVATE ${lib})
  endif()
endforeach()
set_target_properties(wingman PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# `wingman launch --secure` runs deploy/security/make-credentials and deploy/multihost/site-profiles.
target_compile_definitions(wingman PRIVATE WINGMAN_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
