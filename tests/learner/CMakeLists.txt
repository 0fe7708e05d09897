wingman_add_test(learner_tests
  SOURCES gradient_test.cpp algorithm_test.cpp replay_test.cpp checkpoint_test.cpp trainer_test.cpp
  LIBS wingman_learner
  LABELS unit)
