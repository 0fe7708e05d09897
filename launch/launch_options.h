// The `launch` section: a distributed run (one learner, N worker processes, Ape-X style).
// The algorithm, budget (env steps), replay ratio, learning_starts and checkpoint period come from
// the `train` section, the evaluation from `eval`, exploration from `explore` (see exploration).
// The supervisor (launch/supervisor.h) applies the restart, nice and CPU options.
#pragma once

#include <cstdint>
#include <string>

namespace wingman::launch {

struct LaunchOptions {
  uint32_t workers = 3;              // worker processes (2 cores here: a few)
  uint32_t envs_per_worker = 16;     // E: environments per worker, one batched forward pass
  uint64_t weights_every = 50;       // K: the learner broadcasts its weights every K updates
  double max_seconds = 600;          // wall budget, seconds (0: none)
  double target_success = 0.98;      // stop when a validation evaluation reaches this (0: never)
  double eval_period_s = 15;         // held-out evaluation period, seconds
  double metrics_period_s = 1;       // learner metrics / progress period, seconds
  bool restart_workers = true;       // the launcher restarts a worker that dies
  uint32_t max_restarts = 100;       // per run, then the launcher gives up on that worker
  bool restart_learner = true;       // a killed learner is restarted with --resume
  double restart_delay_s = 0.5;      // wait before restarting a dead worker
  uint32_t path_points = 32;         // flown path of an episode summary, downsampled
  // The learner in a session of its own: where the kernel schedules by session (autogroup), it
  // gets as much CPU as all the workers together, at any N (it sets the pace: replay ratio).
  bool learner_own_session = true;
  // For a machine given to training (both off by default). Workers at this nice, each in a
  // session of its own whose autogroup has the same nice: the learner then gets the CPU it asks
  // for before the workers, at any N (docs/performance.md has the measurements). But then any
  // other program on the machine comes before the workers too: next to one busy process,
  // nice-19 workers get about 1.5% of its CPU.
  int32_t worker_nice = 0;
  // CPUs (the last ones of the launcher's affinity set) that only the learner's training thread
  // runs on: the workers, the dashboard and the learner's Fast DDS threads run on the others
  // (launch/learner_cpus.h; ignored when the set has no more CPUs than this). The workers then
  // cannot move away from other load either.
  uint32_t learner_cpus = 0;
  std::string exploration = "apex";  // apex: eps_i over all N * E actors; config: explore section

  template <class V>
  void Visit(V& v) {
    v.Field("workers", workers, "worker processes", 1, 256);
    v.Field("envs_per_worker", envs_per_worker, "environments per worker (E)", 1, 4096);
    v.Field("weights_every", weights_every, "broadcast the weights every K updates", 1, 1000000);
    v.Field("max_seconds", max_seconds, "wall-clock budget in seconds (0: none)", 0.0, 1e7);
    v.Field("target_success", target_success,
            "stop when a validation evaluation reaches this success rate (0: never)", 0.0, 1.0);
    v.Field("eval_period_s", eval_period_s, "held-out evaluation period, seconds", 0.1, 1e6);
    v.Field("metrics_period_s", metrics_period_s, "learner metrics period, seconds", 0.05, 3600);
    v.Field("restart_workers", restart_workers, "restart a worker process that dies");
    v.Field("max_restarts", max_restarts, "worker restarts allowed per run", 0, 1000000);
    v.Field("restart_learner", restart_learner,
            "restart a learner that was killed or crashed, resuming from its newest "
            "training-state checkpoint (also limited by max_restarts)");
    v.Field("restart_delay_s", restart_delay_s, "delay before a restart, seconds", 0.0, 60.0);
    v.Choice("exploration", exploration,
             "apex: fixed eps_i = base^(1 + alpha i / (N E - 1)) over all N * E environments "
             "(explore.apex_base, apex_alpha); config: the explore section in every worker",
             {"apex", "config"});
    v.Field("learner_own_session", learner_own_session,
            "start the learner in its own session: with the kernel's autogroup scheduling it then "
            "gets as much CPU as all the workers together (else one share among N + 1)");
    v.Field("worker_nice", worker_nice,
            "nice value of the worker processes, 0-19; above 0 each also runs in a session of "
            "its own whose scheduling group (autogroup) gets that nice, so that the learner, "
            "which sets the pace, comes first (for a machine given to training: any other "
            "program comes first too)",
            0, 19);
    v.Field("learner_cpus", learner_cpus,
            "CPUs kept for the learner's training thread alone: the last ones the launcher may "
            "use; the workers, the dashboard and the learner's DDS threads run on the others "
            "(0: everything may run anywhere; ignored when there are no more CPUs than this; "
            "for a machine given to training)",
            0, 1024);
    v.Field("path_points", path_points, "points of the downsampled flown path per episode", 2,
            4096);
  }
};

}  // namespace wingman::launch
