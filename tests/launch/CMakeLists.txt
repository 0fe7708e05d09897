# The launch library: the supervisor with real child processes (/bin/sh) on a clock the tests
# step, the participant ids and their RTPS ports, the wingman children's command lines, the
# progress line, summary.json, the learner's CPU split and the choice of stalled workers to
# restart. No DDS, no wingman executable.
wingman_add_test(launch_unit_test
  SOURCES supervisor_test.cpp participant_ids_test.cpp run_children_test.cpp progress_test.cpp
          learner_cpus_test.cpp stall_watch_test.cpp
  LIBS wingman_launch
  LABELS unit TIMEOUT 60)

# `wingman launch`'s job (launch/launch_run.h): the run folder and the checks before it starts.
wingman_add_test(launch_run_test
  SOURCES launch_run_test.cpp
  LIBS wingman_launch_run
  LABELS unit TIMEOUT 60)
