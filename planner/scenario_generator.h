// Scenarios (thesis section 6.2): on a map, the master's FM² path between two free points of the
// flight band, and slave start/goal pairs whose smoothed FM² path comes within `conflict_distance`
// cells of the master's path at the chosen part of the slave's path:
//
//   near-start   conflict at 10-30 % of the slave's arc length
//   middle       40-60 %
//   near-goal    70-90 %          (the ranges are options)
//
// How: a "setup" is one master path, a conflict point C on it and a slave goal G on a line through
// C across the master's path (one FM² second wave, cached); starts are sampled on the far side of
// C at the distance that puts C at the wanted fraction, planned by descent only, smoothed, and
// kept when the closest approach of the smoothed slave path and the master's path is within
// conflict_distance at the wanted fraction. The master's speed and start offset are set so that,
// flown at constant speed, the master reaches the conflict point when the slave does:
//
//   start_offset = s_master(C) - master_speed * (s_slave(C) / slave_speed)
//
// (negative when the master must start later than the slave: it then waits at its first point).
//
// Train and held-out starts are disjoint by construction: every start cell is assigned to one set
// by a seeded hash of (map, cell), so the held-out set never shares a start with any training
// set, whatever their sizes. The held-out starts fly the training setups (the thesis' test: the
// same master paths and goals, new starts), visiting them in turn as often as their count needs.
// Held-out maps are other city seeds, with setups of their own. Everything is seeded and
// deterministic.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "planner/fm2.h"
#include "planner/maps.h"
#include "planner/scenario.h"
#include "planner/smoother.h"

namespace wingman::planner {

// City seeds at or above this are reserved for validation and test maps: training never uses them.
inline constexpr uint64_t kReservedCitySeeds = 2000000;

struct ScenarioOptions {
  // stream: every worker plans fresh training cities (ScenarioStream, scenario_stream.h);
  // library: the fixed training set on train_maps (the thesis' protocol, small test fixtures).
  std::string mode = "stream";
  std::vector<std::string> train_maps = {"city:seed=1"};
  std::vector<std::string> held_out_maps = {"city:seed=1001", "city:seed=1002"};
  std::vector<std::string> places = {"near-start", "middle", "near-goal"};
  int train_per_place = 250;       // training scenarios per place and training map (10 setups)
  int held_out = 1000;             // held-out starts over the training maps (the thesis' test)
  bool held_out_at_most = false;   // held_out is an upper bound: the setups' held-out cells, up to it
  int held_out_map_per_place = 50; // scenarios per place and held-out map
  int starts_per_setup = 25;       // starts sharing one master and goal (one FM² wave)
  double band_min = 3.0;           // flight band: lowest z of start, goal and master end points
  double band_max = 10.0;          // highest z
  double endpoint_clearance = 2.0; // cells from the nearest obstacle for start/goal/master ends
  double conflict_distance = 2.0;  // the slave's path comes this close to the master's (cells)
  double master_min_length = 40.0; // straight-line distance between the master's end points
  double slave_min_length = 35.0;  // straight-line start-goal distance range of the slave
  double slave_max_length = 70.0;
  std::vector<double> near_start = {0.1, 0.3};  // conflict fraction of the slave's arc length
  std::vector<double> middle = {0.4, 0.6};
  std::vector<double> near_goal = {0.7, 0.9};
  double slave_speed = 1.0;        // cells per step
  double master_speed = 1.0;       // cells per step
  double point_spacing = 1.0;      // spacing of slave_path and master paths (cells)
  int max_attempts = 400;          // start samples per setup before it is replaced
  // Masters per scenario in the stream and the validation set: weights of 1, 2, 3, ... masters.
  std::vector<double> masters_weights = {0.5, 0.3, 0.2};
  // Validation: periodic evaluations, the launcher's target and nothing else.
  // One city of each style, three of each size, so that the validation success is not that of a
  // few easy styles.
  std::vector<std::string> validation_maps = {
      "city:seed=2000001,style=blocks,nx=100,ny=100,nz=28",
      "city:seed=2000002,style=dense",
      "city:seed=2000003,style=sparse,nx=140,ny=140,nz=40",
      "city:seed=2000004,style=tall,nx=100,ny=100,nz=28",
      "city:seed=2000005,style=low",
      "city:seed=2000006,style=wide,nx=140,ny=140,nz=40",
      "city:seed=2000007,style=narrow,nx=100,ny=100,nz=28",
      "city:seed=2000008,style=open",
      "city:seed=2000009,style=towers,nx=140,ny=140,nz=40"};
  int validation_per_place = 37;
  // Test cities (tier T3 and the tiers built on it), flown only at the end and by `wingman eval`.
  int test_cities = 10;         // city:seed=3000001.. with style=mixed
  int test_per_place = 34;      // scenarios per place and test city
  // The stream (mode = stream).
  int stream_setups_per_place = 3;  // setups per place of each fresh city
  int stream_window = 4;            // cities flown at once (the newest ones)
  int64_t stream_refresh_steps = 100000;  // env steps of an EnvBatch between two fresh cities
  bool stream_wait = false;  // at a refresh, wait for the next window (reproducible) or go on

  // Not configuration keys: the map, FM² and smoothing options used (see Use()).
  CityOptions city;
  Fm2Options fm2;
  SmootherOptions smooth;

  template <class V>
  void Visit(V& v) {
    v.Choice("mode", mode,
             "stream: each worker plans fresh training cities while it trains; library: the "
             "fixed set on train_maps (the thesis' protocol)",
             {"stream", "library"});
    v.Field("train_maps", train_maps, "map specs of the training scenarios (mode = library)");
    v.Field("held_out_maps", held_out_maps, "map specs of the held-out maps (other city seeds)");
    v.Field("places", places, "conflict places to generate: near-start, middle, near-goal");
    v.Field("train_per_place", train_per_place, "training scenarios per place and training map", 0, 1000000);
    v.Field("held_out", held_out, "held-out starts over the training maps (disjoint from training)", 0, 1000000);
    v.Field("held_out_at_most", held_out_at_most,
            "held_out is an upper bound: as many held-out starts as the training setups have "
            "start cells for (false: fewer is an error)");
    v.Field("held_out_map_per_place", held_out_map_per_place, "scenarios per place and held-out map", 0, 1000000);
    v.Field("starts_per_setup", starts_per_setup, "starts sharing one master path and slave goal", 1, 1000000);
    v.Field("band_min", band_min, "flight band: lowest z of the end points (cells)", 0.0, 1e4);
    v.Field("band_max", band_max, "flight band: highest z of the end points (cells)", 0.0, 1e4);
    v.Field("endpoint_clearance", endpoint_clearance, "clearance of the end points (cells)", 0.0, 100.0);
    v.Field("conflict_distance", conflict_distance, "how close the slave's path comes to the master's (cells)", 0.0, 100.0);
    v.Field("master_min_length", master_min_length, "least distance between the master's end points", 1.0, 1e5);
    v.Field("slave_min_length", slave_min_length, "least start-goal distance of the slave", 1.0, 1e5);
    v.Field("slave_max_length", slave_max_length, "largest start-goal distance of the slave", 1.0, 1e5);
    v.Field("near_start", near_start, "conflict fraction range near the start [lo, hi]", 0.0, 1.0);
    v.Field("middle", middle, "conflict fraction range in the middle [lo, hi]", 0.0, 1.0);
    v.Field("near_goal", near_goal, "conflict fraction range near the goal [lo, hi]", 0.0, 1.0);
    v.Field("slave_speed", slave_speed, "slave speed, cells per step", 1e-3, 100.0);
    v.Field("master_speed", master_speed, "master speed, cells per step", 1e-3, 100.0);
    v.Field("point_spacing", point_spacing, "spacing of the stored paths (cells)", 0.05, 10.0);
    v.Field("max_attempts", max_attempts, "start samples per setup before it is replaced", 1, 1000000);
    v.Field("masters_weights", masters_weights,
            "stream and validation: weights of 1, 2, 3, ... masters per scenario", 0.0, 1e6);
    v.Field("validation_maps", validation_maps,
            "validation maps (periodic evaluations, launch.target_success; city seeds >= 2000000)");
    v.Field("validation_per_place", validation_per_place, "validation scenarios per place and map", 1, 100000);
    v.Field("test_cities", test_cities, "test cities of tier T3 (city:seed=3000001.., style=mixed)", 1, 1000);
    v.Field("test_per_place", test_per_place, "test scenarios per place and test city", 1, 100000);
    v.Field("stream_setups_per_place", stream_setups_per_place,
            "stream: setups (master path and goal) per place of each fresh city", 1, 1000);
    v.Field("stream_window", stream_window, "stream: cities flown at once (the newest)", 1, 1000);
    v.Field("stream_refresh_steps", stream_refresh_steps,
            "stream: env steps of an environment batch between two fresh cities", 1, 1e12);
    v.Field("stream_wait", stream_wait,
            "stream: at a refresh, wait for the next city (true: the run depends on the seed "
            "only) or, when it is not planned yet, keep flying the current ones (false: never "
            "waits for the planner)");
  }
  bool IsValid(std::string* why) const;

  // Takes the city defaults, FM² and smoothing options from the other config sections.
  ScenarioOptions& Use(const MapOptions& map, const Fm2Options& fm2_options, const SmootherOptions& smooth_options) {
    city = map.city;
    fm2 = fm2_options;
    smooth = smooth_options;
    return *this;
  }
  // A quick fixture for tests: the default map, a few scenarios of each place, no held-out maps.
  static ScenarioOptions Small();
  // The conflict fraction range of a place.
  std::pair<double, double> Range(ConflictPlace place) const;
};

enum class ScenarioSet { kTrain, kHeldOut, kHeldOutMaps, kValidation };

// The city seed of a `city:seed=S...` spec (false for other specs).
bool CitySeedOf(const std::string& spec, uint64_t* seed);
// A training city of the stream: seed in [1, kReservedCitySeeds), style mixed.
std::string StreamCitySpec(uint64_t seed, uint64_t stream, uint64_t index);
// Test city i (0-based) of tier T3: city:seed=3000001+i,style=mixed.
std::string TestCitySpec(int i);

class ScenarioLibrary {
 public:
  // Throws std::invalid_argument on invalid options (the message says which).
  ScenarioLibrary(const ScenarioOptions& options, uint64_t seed);

  // Generated on first use and kept; thread-safe. Throw ScenarioError if a map cannot hold the
  // wanted scenarios (e.g. no free points in the flight band).
  const std::vector<Scenario>& Train();
  // Same maps, masters and slave goals as Train() (its setups, in turn, as many passes as the
  // count needs), disjoint start cells; generates Train() first. With train_per_place = 0 the
  // held-out starts draw setups of their own.
  const std::vector<Scenario>& HeldOut();
  const std::vector<Scenario>& HeldOutMaps();  // other maps
  const std::vector<Scenario>& Validation();   // validation_maps, masters_weights masters
  const std::vector<Scenario>& Get(ScenarioSet set);

  const ScenarioOptions& options() const { return options_; }
  uint64_t seed() const { return seed_; }

  // The set a start cell of a map belongs to (kTrain or kHeldOut): the disjointness rule.
  ScenarioSet StartSet(const std::string& map_id, int64_t cell) const;

 private:
  std::vector<Scenario> Generate(ScenarioSet set);
  ScenarioOptions options_;
  uint64_t seed_;
  std::mutex mutex_;
  bool have_[4] = {false, false, false, false};
  std::vector<Scenario> sets_[4];
  std::vector<std::vector<uint64_t>> train_setups_;  // per (training map, place): setups used
};

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Generates `count` scenarios of one place on one map (the building block of ScenarioLibrary).
// `set` selects which start cells may be used (kTrain or kHeldOut, see StartSet); the setups
// (masters, goals) depend only on (seed, map, place), so both sets share them.
// `masters_weights` (empty: one master each) draws each scenario's number of masters; the
// masters after the first cross the slave's path elsewhere, from any direction and height.
std::vector<Scenario> GenerateScenarios(const std::string& map_spec, ConflictPlace place, int count,
                                        const ScenarioOptions& options, uint64_t seed,
                                        ScenarioSet set = ScenarioSet::kTrain,
                                        const std::vector<double>& masters_weights = {});

}  // namespace wingman::planner
