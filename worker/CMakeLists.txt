# wingman_worker: the UAV avoidance environment (thesis section 6.2), EnvBatch, baselines. No DDS:
# the transport helper appends its non-DDS worker files (worker_loop.*) to WINGMAN_WORKER_SOURCES.
set(WINGMAN_WORKER_SOURCES
  prepared_scenario.cpp
  uav_env.cpp
  oracle.cpp
  env_batch.cpp
  scenario_feed.cpp
  baselines.cpp
  scenario_file.cpp
  training_scenarios.cpp
  training_feed.cpp
)
add_library(wingman_worker STATIC ${WINGMAN_WORKER_SOURCES})
target_link_libraries(wingman_worker PUBLIC wingman_planner wingman_common Eigen3::Eigen)
