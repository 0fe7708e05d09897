// The `report` and `compare` configuration sections (assembled in app/app_config.h), so that
// `wingman compare --print-config` documents every knob and a comparison can be a config file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wingman::report {

struct ReportConfig {
  std::string out = "report";  // output folder of `wingman report` / `wingman compare`
  std::string title = "Wingman: algorithm comparison";
  template <class V>
  void Visit(V& v) {
    v.Field("out", out, "output folder (index.html, summary.md, figures/, report.json)");
    v.Field("title", title, "title of the report");
  }
};

struct CompareOptions {
  std::vector<std::string> algos = {"dqn", "ddqn", "dueling", "a3c", "ppo"};
  int seeds = 3;                 // seeds per algorithm: seed = 1 .. seeds
  int64_t budget = 3000000;      // environment steps per run (PPO needs about 3 M here)
  int workers = 2;               // worker processes of a DDS run
  std::string transport = "auto";  // auto: DDS (`wingman launch`) for the DQN family when it is
                                   // built, else in-process; inproc; dds
  // Extra rows: config files or preset names (thesis: deploy/presets/thesis.yaml).
  std::vector<std::string> presets = {};
  std::string sweep;             // key=v1,v2,...: every algorithm x seed x value
  // Every row once per conflict place of scenarios.places, trained and tested on that place alone
  // (the thesis' experiment: one master path and goal, random starts).
  bool split_places = false;
  int eval_episodes = 1000;      // held-out evaluation of every run (the thesis' 1000 starts)
  int eval_envs = 50;            // environments stepped at once by the evaluator
  int64_t eval_every = 0;        // periodic evaluations per run (env steps; 0: budget / 8)
  int periodic_episodes = 200;   // episodes of a periodic evaluation (learning curves)
  double run_timeout_s = 0;      // wall-clock limit of one run (0: RunTimeout(budget))
  template <class V>
  void Visit(V& v) {
    v.Field("algos", algos, "algorithms to compare: dqn, ddqn, dueling, a3c, ppo, ppo-lstm");
    v.Field("seeds", seeds, "seeds per algorithm (seed = 1 .. seeds)", 1, 100);
    v.Field("budget", budget, "environment steps per run", 1, 1e12);
    v.Field("workers", workers, "worker processes of a DDS run", 1, 256);
    v.Choice("transport", transport,
             "auto: over DDS (wingman launch) where the algorithm supports it, else in-process",
             {"auto", "inproc", "dds"});
    v.Field("presets", presets,
            "config files or names of deploy/presets/NAME.yaml run as extra rows (label = the stem)");
    v.Field("sweep", sweep, "key=v1,v2,...: run every algorithm and seed for each value");
    v.Field("split_places", split_places,
            "run every row once per conflict place of scenarios.places, on that place alone");
    v.Field("eval_episodes", eval_episodes, "held-out episodes of each run's final evaluation", 1, 1000000);
    v.Field("eval_envs", eval_envs, "environments stepped at once by the evaluator", 1, 4096);
    v.Field("eval_every", eval_every, "env steps between periodic evaluations (0: budget / 8)", 0, 1e12);
    v.Field("periodic_episodes", periodic_episodes, "episodes of a periodic evaluation", 1, 1000000);
    v.Field("run_timeout_s", run_timeout_s,
            "wall-clock limit of one run, seconds; a run stopped by it is evaluated from its last "
            "checkpoint and marked timed out (0: 300 s + budget / 1000 env steps per s)",
            0.0, 1e7);
  }
  // The limit a run gets: the configured one, else 300 s for start-up (scenario library, DDS
  // discovery) and the final evaluation plus the budget at 1000 env steps/s, a rate far below
  // every algorithm measured here (the slowest, DQN over DDS, runs at several thousand).
  double RunTimeout() const { return run_timeout_s > 0 ? run_timeout_s : 300.0 + budget / 1000.0; }
};

}  // namespace wingman::report
