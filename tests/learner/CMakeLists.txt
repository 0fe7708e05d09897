wingman_add_test(learner_tests
  SOURCES gradient_test.cpp algorithm_test.cpp replay_test.cpp checkpoint_test.cpp trainer_test.cpp
          k_of_n_test.cpp evaluate_test.cpp
  LIBS wingman_learner
  LABELS unit)


# The learning test on the UAV environment: DDQN in one process, >= 90% held-out goal.
if(TARGET wingman_worker)
  wingman_add_test(learner_uav_learning_test
    SOURCES uav_learning_test.cpp
    LIBS wingman_learner wingman_worker
    LABELS integration
    TIMEOUT 600)
endif()

# Learning core II (A3C/A2C, PPO, LSTM): unit tests, and learning tests on tiny tasks.
wingman_add_test(learner_pg_tests
  SOURCES lstm_test.cpp actor_critic_test.cpp advantage_test.cpp a3c_test.cpp ppo_test.cpp
          on_policy_metrics_test.cpp
  LIBS wingman_learner
  LABELS unit)
target_include_directories(learner_pg_tests PRIVATE ${PROJECT_SOURCE_DIR})
wingman_add_test(learner_pg_learning_tests
  SOURCES ppo_learning_test.cpp
  LIBS wingman_learner
  LABELS integration
  TIMEOUT 600)
target_include_directories(learner_pg_learning_tests PRIVATE ${PROJECT_SOURCE_DIR})
if(TARGET wingman_worker)
  wingman_add_test(learner_pg_uav_learning_tests
    SOURCES ppo_uav_learning_test.cpp
    LIBS wingman_learner wingman_worker
    LABELS integration
    TIMEOUT 900)
  wingman_add_test(learner_pg_uav_memory_tests
    SOURCES ppo_uav_memory_test.cpp
    LIBS wingman_learner wingman_worker
    LABELS integration slow
    TIMEOUT 1800)
endif()

# Generalisation end to end (build/wingman train on the stream, then tier T3 on unseen cities),
# three seeds, k of n; several minutes.
if(TARGET wingman)
  wingman_add_test(learner_generalisation_test
    SOURCES generalisation_test.cpp
    LIBS wingman_common
    LABELS integration slow
    TIMEOUT 1800)
  target_compile_definitions(learner_generalisation_test PRIVATE WINGMAN_BINARY="$<TARGET_FILE:wingman>")
  add_dependencies(learner_generalisation_test wingman)
endif()
