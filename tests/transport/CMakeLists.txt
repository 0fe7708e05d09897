wingman_add_test(transport_unit_test
  SOURCES learner_inbox_test.cpp stalled_worker_test.cpp inproc_transport_test.cpp
          weights_auth_test.cpp process_test.cpp
  LIBS wingman_transport
  LABELS unit TIMEOUT 60)
if(TARGET wingman_dds)
  wingman_add_test(transport_dds_test
    SOURCES qos_profile_test.cpp dds_transport_test.cpp worker_discovery_dds_test.cpp
    LIBS wingman_dds
    LABELS dds TIMEOUT 120)
endif()

# `wingman launch` end to end: learner and worker processes of the wingman binary on loopback.
if(TARGET wingman_dds AND TARGET wingman)
  wingman_add_test(transport_launch_test
    SOURCES launch_test.cpp
    LIBS wingman_dds wingman_learner wingman_worker wingman_planner
    LABELS dds TIMEOUT 900)
  target_compile_definitions(transport_launch_test PRIVATE WINGMAN_BINARY="$<TARGET_FILE:wingman>")
  add_dependencies(transport_launch_test wingman)
endif()
