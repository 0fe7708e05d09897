wingman_add_test(transport_unit_test
  SOURCES learner_inbox_test.cpp inproc_transport_test.cpp
  LIBS wingman_transport
  LABELS unit TIMEOUT 60)
if(TARGET wingman_dds)
  wingman_add_test(transport_dds_test
    SOURCES qos_profile_test.cpp dds_transport_test.cpp
    LIBS wingman_dds
    LABELS dds TIMEOUT 120)
endif()
