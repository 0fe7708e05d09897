# wingman_planner: voxel maps, Fast Marching, FM², Ceres path smoothing, scenarios. No DDS.
add_library(wingman_planner STATIC
  voxel_map.cpp
  scenario.cpp
  maps.cpp
  edt.cpp
  fast_marching.cpp
  untidy_marching.cpp
  fm2.cpp
  path.cpp
  smoother.cpp
  scenario_generator.cpp
  scenario_stream.cpp
  svg.cpp
  plan_command.cpp
)
target_link_libraries(wingman_planner PUBLIC wingman_common Eigen3::Eigen Ceres::ceres octomap octomath)
# The Eikonal update and the EDT select among candidate solutions with compares, not branches:
# without errno from sqrt and with no floating-point traps (the planner reads neither) GCC can
# turn those selects into minss/maxss/blends and sqrt into one instruction.
set_source_files_properties(fast_marching.cpp untidy_marching.cpp edt.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
