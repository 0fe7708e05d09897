# Reliability (issue 10): training-state checkpoints (unit), and real-process fault tests over DDS
# (labels dds, slow): the wingman executable with workers and learners killed, stopped and resumed,
# a secured launch, and a rogue publisher on the run's domain. Each fault test has its own domain.
wingman_add_test(reliability_unit_tests
  SOURCES learner_state_test.cpp
  LIBS wingman_learner
  LABELS unit TIMEOUT 60)
