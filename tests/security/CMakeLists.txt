# DDS-Security tests (label dds): credentials from deploy/security/make-credentials, made into this
# build folder at test time (never committed); Fast DDS linked directly with the IDL types.
set(WINGMAN_MAKE_CREDENTIALS ${PROJECT_SOURCE_DIR}/deploy/security/make-credentials)

wingman_add_test(security_tests
  SOURCES security_test.cpp
  LIBS wingman_idl fastrtps
  LABELS dds
  TIMEOUT 120)
target_include_directories(security_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(security_tests PRIVATE
  WINGMAN_MAKE_CREDENTIALS="${WINGMAN_MAKE_CREDENTIALS}"
  WINGMAN_SECURITY_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")

# A learner-shaped and a worker-shaped DDS process for the multi-host test (deploy/multihost).
add_executable(wingman_dds_probe dds_probe.cpp)
target_include_directories(wingman_dds_probe PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(wingman_dds_probe PRIVATE wingman_idl fastrtps)
set_target_properties(wingman_dds_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Many hosts on one machine: network namespaces + veth pairs (needs root; exit 77 = skipped).
set(WINGMAN_NETNS_TEST ${PROJECT_SOURCE_DIR}/deploy/multihost/netns-test)
add_test(NAME multihost_netns_discovery_server
  COMMAND ${WINGMAN_NETNS_TEST} --workers 2 --discovery server --unsecured-trusted-network
          --domain 61 --probe $<TARGET_FILE:wingman_dds_probe>)
add_test(NAME multihost_netns_secure_peers
  COMMAND ${WINGMAN_NETNS_TEST} --workers 2 --discovery peers --secure --domain 62
          --probe $<TARGET_FILE:wingman_dds_probe>)
# The same with the real `wingman learner` and `wingman worker` processes, and training across
# the namespaces.
add_test(NAME multihost_netns_wingman_training
  COMMAND ${WINGMAN_NETNS_TEST} --workers 2 --discovery peers --unsecured-trusted-network
          --domain 63 --processes wingman --wingman $<TARGET_FILE:wingman>)
add_test(NAME multihost_netns_wingman_training_secure
  COMMAND ${WINGMAN_NETNS_TEST} --workers 2 --discovery peers --secure --domain 65
          --processes wingman --wingman $<TARGET_FILE:wingman>)
set_tests_properties(multihost_netns_discovery_server multihost_netns_secure_peers
  multihost_netns_wingman_training multihost_netns_wingman_training_secure PROPERTIES
  LABELS slow TIMEOUT 240 SKIP_RETURN_CODE 77)
# The two with real processes alone: in a clean-clone CI run (2026-12-20), beside the rogue-sample
# fault test, the secured worker 1 came back once after its link was restored (one heartbeat)
# and was then silent for 40 s; alone it came back every time (3 of 3, 47-51 s).
set_tests_properties(multihost_netns_wingman_training multihost_netns_wingman_training_secure
  PROPERTIES RUN_SERIAL TRUE)

# The transport's own learner (transport/learner_dds.cpp) secured through site-profiles' XML.
wingman_add_test(security_transport_tests
  SOURCES transport_security_test.cpp
  LIBS wingman_dds
  LABELS dds
  TIMEOUT 120)
target_include_directories(security_transport_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(security_transport_tests PRIVATE
  WINGMAN_MAKE_CREDENTIALS="${WINGMAN_MAKE_CREDENTIALS}"
  WINGMAN_SITE_PROFILES="${PROJECT_SOURCE_DIR}/deploy/multihost/site-profiles"
  WINGMAN_QOS_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/wingman.xml"
  WINGMAN_SECURITY_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")

# The systemd units of deploy/multihost parse cleanly (any warning fails; 77 = no systemd-analyze).
add_test(NAME multihost_systemd_units
  COMMAND bash -c "command -v systemd-analyze >/dev/null || exit 77; out=$(systemd-analyze verify --man=no \"$0\"/*.service 2>&1); echo \"$out\"; [ -z \"$out\" ]"
          ${PROJECT_SOURCE_DIR}/deploy/multihost/systemd)
set_tests_properties(multihost_systemd_units PROPERTIES LABELS unit TIMEOUT 60 SKIP_RETURN_CODE 77)
