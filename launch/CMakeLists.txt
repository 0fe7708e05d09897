# wingman_launch: the supervisor of a distributed run (start, restart, parent death, CPUs and
# nice, stop order, restarts of stalled workers), the wingman child processes' command lines, the
# participant ids and their RTPS ports, --secure's profiles, the progress line and summary.json.
# No DDS.
add_library(wingman_launch STATIC supervisor.cpp participant_ids.cpp run_children.cpp progress.cpp
            run_summary.cpp secure_profiles.cpp learner_cpus.cpp stall_watch.cpp)
target_include_directories(wingman_launch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wingman_launch PUBLIC wingman_common wingman_transport)
# --secure runs deploy/security/make-credentials and deploy/multihost/site-profiles.
target_compile_definitions(wingman_launch PRIVATE WINGMAN_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")

# wingman_launch_dds: the learner's DDS transport with launch.learner_cpus applied.
add_library(wingman_launch_dds STATIC learner_cpus_dds.cpp)
target_link_libraries(wingman_launch_dds PUBLIC wingman_launch wingman_dds)

# wingman_launch_run: `wingman launch`'s job (launch_run.h), the supervised run with its test
# tiers, which the report library flies.
add_library(wingman_launch_run STATIC launch_run.cpp)
target_link_libraries(wingman_launch_run PUBLIC wingman_launch wingman_report)
