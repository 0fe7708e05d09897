// Configuration of the UAV avoidance environment (thesis section 6.2, eq. 6.1-6.7).
// The thesis constants are the defaults; every value is documented where it is declared.
#pragma once

#include <cstdint>
#include <string>

namespace wingman::worker {

inline constexpr int kMaxMasters = 16;  // upper bound of EnvOptions::masters

struct EnvOptions {
  double speed = 1.0;                   // v of eq. 6.3-6.4, cells per step
  std::string collision = "dynamic";    // master collision rule: "path" (thesis tube) | "dynamic"
  std::string observation = "sensing";  // "thesis" (eq. 6.1, 3 values) | "sensing" (14 values)
  int masters = 1;                      // master UAVs used from each scenario (its first tracks)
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

  template <class V>
  void Visit(V& v) {
    v.Field("speed", speed, "slave speed v in cells per step (eq. 6.3-6.4)", 0.05, 5.0);
    v.Choice("collision", collision,
             "master collision rule: path = keep master_separation from every point of the "
             "master's path (thesis), dynamic = from the moving master at the same step",
             {"path", "dynamic"});
    v.Choice("observation", observation,
             "observation: thesis = slave position relative to the goal (eq. 6.1, 3 values), "
             "sensing = goal, nearest master, vertical clearance, altitude, progress (14 values)",
             {"thesis", "sensing"});
    v.Field("masters", masters, "number of master UAVs (the scenario's first tracks)", 1,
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
  }
};

}  // namespace wingman::worker
