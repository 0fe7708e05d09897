# Reliability: training-state checkpoints (unit), and real-process fault tests over DDS
# (labels dds, slow): the wingman executable with workers and learners killed, stopped and resumed,
# a secured launch, and a rogue publisher on the run's domain. Each fault test has its own domain.
wingman_add_test(reliability_unit_tests
  SOURCES learner_state_test.cpp
  LIBS wingman_learner
  LABELS unit TIMEOUT 60)

if(TARGET wingman_dds AND TARGET wingman)
  # A hostile participant: the workers' own DDS writer publishing bad samples and a flood.
  add_executable(wingman_rogue rogue_dds.cpp)
  target_link_libraries(wingman_rogue PRIVATE wingman_dds nlohmann_json::nlohmann_json)
  set_target_properties(wingman_rogue PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

  wingman_add_test(reliability_fault_tests
    SOURCES fault_test.cpp
    LIBS wingman_learner wingman_transport
    LABELS dds slow
    TIMEOUT 900)
  target_compile_definitions(reliability_fault_tests PRIVATE
    WINGMAN_BINARY="${WINGMAN_BINARY}" WINGMAN_ROGUE="$<TARGET_FILE:wingman_rogue>")
  add_dependencies(reliability_fault_tests wingman wingman_rogue)
endif()
