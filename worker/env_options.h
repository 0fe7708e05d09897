// Configuration of the UAV avoidance environment (thesis section 6.2, eq. 6.1-6.7).
// The thesis constants are the defaults; every value is documented where it is declared.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wingman::worker {

inline constexpr int kMaxMasters = 16;       // upper bound of EnvOptions::masters
inline constexpr int kMaxSensingDelay = 16;  // upper bound of EnvOptions::sensing_delay

struct EnvOptions {
  double speed = 1.0;                   // v of eq. 6.3-6.4, cells per step
  std::string collision = "dynamic";    // master collision rule: "path" (thesis tube) | "dynamic"
  std::string observation = "local";  // "thesis" (eq. 6.1, 3) | "sensing" (14) | "local" (26)
  int masters = 0;                    // master UAVs used from each scenario (0: all its tracks)
  std::string master_timing = "meet";   // "meet": time each master to meet the slave flown straight
                                        // at their closest approach; "scenario": its start_offset
  double goal_radius = 1.0;             // cells: within this distance of the goal the episode ends
  double building_radius = 0.5;      // cells: clearance below this (or an occupied cell) collides
  double master_separation = 2.0;    // cells: the slave must keep this far from a master
  double reward_goal = 150.0;        // r_goal (eq. 6.7)
  double reward_collision = -100.0;  // r_collision (eq. 6.7): building, master, leaving the map
  double reward_exponent = 0.4;      // r_s = 1 - (d_g / d_gmax)^exponent (eq. 6.6)
  int max_steps = 0;                 // step limit (timeout); 0 = auto: 2 * L / v + 20 per scenario
  double sensing_range = 10.0;       // cells: scale of the master's relative position (sensing)
  int path_record_every = 2;         // keep every n-th position of the flown path
  // Per-episode variation of the masters (dynamic mode), drawn with the env's RNG at each reset:
  std::vector<double> master_speed_scale = {1.0, 1.0};  // [lo, hi]: each master's speed factor
  double timing_jitter = 0.0;  // steps: each master arrives up to this early or late (uniform)
  // Imperfect sensing of the masters (the observation only; collisions use the true positions):
  double sensing_noise = 0.0;  // standard deviation of the observed master positions, cells
  bool sensing_noise_draw = false;  // each episode draws its standard deviation from U[0, sensing_noise]
  int sensing_delay = 0;       // steps: the observation shows the masters as they were then
  double sensing_miss = 0.0;   // probability per step and master that it is not observed
  // Dynamic mode: the share of episodes flown under the static tube instead (drawn at each reset),
  // so that one policy learns both rules; the observation says which rule an episode has.
  double path_fraction = 0.0;

  template <class V>
  void Visit(V& v) {
    v.Field("speed", speed, "slave speed v in cells per step (eq. 6.3-6.4)", 0.05, 5.0);
    v.Choice("collision", collision,
             "master collision rule: path = keep master_separation from every point of the "
             "master's path (thesis), dynamic = from the moving master at the same step",
             {"path", "dynamic"});
    v.Choice("observation", observation,
             "observation: thesis = slave position relative to the goal (eq. 6.1, 3 values), "
             "sensing = goal, nearest master, vertical clearance, altitude, progress, scaled by "
             "the map's size (14 values), local = the same in fixed units, the three nearest "
             "masters with their closest approach, and the clearance ahead and a look-ahead per action (55 values, "
             "worker/observation.h)",
             {"thesis", "sensing", "local"});
    v.Field("masters", masters,
            "master UAVs flown from each scenario: its first tracks (0: all of them)", 0,
            kMaxMasters);
    v.Choice("master_timing", master_timing,
             "dynamic mode: meet = each master starts so that it meets the slave flown straight "
             "at their closest approach, scenario = use the scenario's start_offset",
             {"meet", "scenario"});
    v.Field("goal_radius", goal_radius, "episode ends at the goal within this distance, cells",
            0.05, 10.0);
    v.Field("building_radius", building_radius,
            "collision with a building when the clearance is below this, cells", 0.0, 5.0);
    v.Field("master_separation", master_separation,
            "collision with a master closer than this, cells (thesis: 2)", 0.1, 20.0);
    v.Field("reward_goal", reward_goal, "reward for reaching the goal, r_goal (eq. 6.7)", -1e6,
            1e6);
    v.Field("reward_collision", reward_collision,
            "reward for a collision or leaving the map, r_collision (eq. 6.7)", -1e6, 1e6);
    v.Field("reward_exponent", reward_exponent, "exponent of the step reward (eq. 6.6)", 0.01,
            10.0);
    v.Field("max_steps", max_steps, "step limit per episode (0: 2 * path length / speed + 20)", 0,
            1000000);
    v.Field("sensing_range", sensing_range,
            "sensing observation: the master's relative position is divided by this, cells", 1.0,
            1000.0);
    v.Field("path_record_every", path_record_every,
            "record every n-th position of the flown path for the episode summary", 1, 1000);
    v.Field("master_speed_scale", master_speed_scale,
            "dynamic mode: each master's speed is multiplied by a factor drawn uniformly from "
            "[lo, hi] at every reset",
            0.05, 20.0);
    v.Field("timing_jitter", timing_jitter,
            "dynamic mode: each master reaches the meeting point up to this many steps early or "
            "late (uniform, drawn at every reset)",
            0.0, 1000.0);
    v.Field("sensing_noise", sensing_noise,
            "standard deviation of the observed master positions, cells (observation only)", 0.0,
            100.0);
    v.Field("sensing_noise_draw", sensing_noise_draw,
            "draw each episode's standard deviation uniformly from [0, sensing_noise] at its reset "
            "(false: every episode has sensing_noise)");
    v.Field("sensing_delay", sensing_delay,
            "steps by which the observed master positions lag the true ones", 0, 16);
    v.Field("sensing_miss", sensing_miss,
            "probability per step and master that the master is not observed", 0.0, 1.0);
    v.Field("path_fraction", path_fraction,
            "dynamic mode: probability that an episode is flown under the static tube "
            "(collision = path) instead, drawn at every reset",
            0.0, 1.0);
  }
};

// What training varies on top of the env section (scenarios.mode either way): the masters' speed
// and timing, and imperfect sensing, so that a policy does not rely on meeting exactly one
// master at exactly the planned moment. Evaluations fly the env section as it is (and the test
// tiers their own conditions).
struct TrainingVariation {
  std::vector<double> master_speed_scale = {0.5, 2.0};
  double timing_jitter = 6.0;
  double sensing_noise = 2.0;
  double sensing_miss = 0.05;
  double path_fraction = 0.2;
  template <class V>
  void Visit(V& v) {
    v.Field("master_speed_scale", master_speed_scale,
            "training: each master's speed factor, drawn from [lo, hi] at every reset", 0.05, 20.0);
    v.Field("timing_jitter", timing_jitter,
            "training: masters arrive up to this many steps early or late", 0.0, 1000.0);
    v.Field("sensing_noise", sensing_noise,
            "training: largest standard deviation of the observed master positions, cells; each "
            "episode draws its own uniformly from [0, this]",
            0.0, 100.0);
    v.Field("sensing_miss", sensing_miss, "training: probability a master is not observed in a step",
            0.0, 1.0);
    v.Field("path_fraction", path_fraction,
            "training: share of the episodes flown under the static tube (the thesis' rule, "
            "tier T8) when env.collision = dynamic",
            0.0, 1.0);
  }
  // Training as evaluation: the nominal masters, perfect sensing.
  static TrainingVariation None() { return {{1.0, 1.0}, 0.0, 0.0, 0.0, 0.0}; }
  EnvOptions Apply(EnvOptions env) const {
    env.master_speed_scale = master_speed_scale;
    env.timing_jitter = timing_jitter;
    env.sensing_noise = sensing_noise;
    env.sensing_noise_draw = sensing_noise > 0.0;
    env.sensing_miss = sensing_miss;
    env.path_fraction = env.collision == "dynamic" ? path_fraction : 0.0;
    return env;
  }
};

}  // namespace wingman::worker
