# wingman_learner: Eigen networks (nn/), replay, the DQN family, exploration, the in-process
# trainer. Eigen and wingman_common only: never Fast DDS (the transport wraps these objects).
# To add an algorithm, append its .cpp files to WINGMAN_LEARNER_SOURCES.
set(WINGMAN_LEARNER_SOURCES
  nn/layers.cpp
  nn/loss.cpp
  nn/optimizer.cpp
  nn/init.cpp
  nn/network.cpp
  nn/checkpoint.cpp
  learner_state.cpp
  replay.cpp
  exploration.cpp
  q_learning.cpp
  dqn.cpp
  double_dqn.cpp
  acting_policy.cpp
  evaluation.cpp
  trainer.cpp
  nn/lstm.cpp
  nn/actor_critic.cpp
  advantage.cpp
  policy_loss.cpp
  rollout.cpp
  a3c.cpp
  ppo.cpp
  on_policy_metrics.cpp
  on_policy_trainer.cpp
  best_checkpoint.cpp
  train_config.cpp
  train_run.cpp
)
add_library(wingman_learner STATIC ${WINGMAN_LEARNER_SOURCES})
target_link_libraries(wingman_learner PUBLIC wingman_common Eigen3::Eigen)
# GCC 12 reports -Wmaybe-uninitialized inside its own avx512fintrin.h when Eigen's AVX-512 kernels
# are inlined (-march=native here); a known false positive, so it is silenced for Eigen users.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(wingman_learner PUBLIC -Wno-maybe-uninitialized)
endif()
