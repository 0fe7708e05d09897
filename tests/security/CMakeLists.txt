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
