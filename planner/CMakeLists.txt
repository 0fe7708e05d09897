# wingman_planner: voxel maps, Fast Marching, FM², Ceres path smoothing, scenarios. No DDS.
add_library(wingman_planner STATIC
  voxel_map.cpp
  scenario.cpp
  maps.cpp
  edt.cpp
  fast_marching.cpp
  fm2.cpp
  path.cpp
  smoother.cpp
  scenario_generator.cpp
  svg.cpp
)
target_link_libraries(wingman_planner PUBLIC wingman_common Eigen3::Eigen Ceres::ceres octomap octomath)
