// The evaluation protocol: a validation set for everything that training may look at (periodic
// evaluations, launch.target_success), and test tiers flown only at the end of a run and by
// `wingman eval --tier`. Every set is generated from seeds training never uses (validation cities
// from 2000001, test cities from 3000001; the stream's cities lie below kReservedCitySeeds), and
// every tier is flown by the learned policy and by the `straight` and `avoider` baselines on the
// same episodes.
//
//   T1  the thesis' test: new starts on the training setups (scenarios.mode = library only)
//   T2  new setups (masters, goals, starts) on training cities
//   T3  test_cities unseen cities of the training styles (style mixed)
//   T4  maps that no generator of the project made (tests/data/maps/unseen/, made by its
//       make_maps.py) and any --map SPEC
//   T5  the T3 cities with two (part "2-masters") and three ("3-masters") masters
//   T6  the T3 scenarios with the masters at 0.5x and 2x speed and arriving up to 8 steps early
//       or late (parts speed-0.5x, speed-2x, timing-8)
//   T7  the T3 scenarios sensed badly: position noise of 0.5, 1 and 2 cells, a one-step delay, a
//       master missed with probability 0.1 per step (parts noise-0.5, noise-1, noise-2,
//       delay-1, miss-0.1)
//   T8  the T3 scenarios with the thesis' static tube (env.collision = path)
//
// A tier of several parts flies each part on its whole scenario set (up to `episodes` each) and
// reports every part and the tier as a whole; success rates carry Wilson 95 % intervals.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "planner/scenario.h"
#include "planner/scenario_generator.h"
#include "report/evaluation.h"
#include "worker/env_options.h"

namespace wingman::report {

struct TierPart {
  std::string name;  // e.g. "noise-1"; the tier's name for a one-part tier
  std::vector<planner::Scenario> scenarios;
  worker::EnvOptions env;
  // The avoidability check (worker::KeepAvoidable) of the scenarios planned for the part: how
  // many were searched and how many had no flight to the goal (left out).
  int64_t checked = 0, unavoidable = 0;
};

struct Tier {
  std::string name;  // T1 .. T8
  std::string description;
  std::vector<TierPart> parts;
};

struct TierRequest {
  planner::ScenarioOptions scenarios;  // with Use() applied
  worker::EnvOptions env;              // the nominal environment (the run's env section)
  uint64_t seed = 1;                   // the run's master seed
  int64_t episodes = 1000;             // per part
  std::vector<std::string> maps;       // T4: the map files (default: DefaultT4Maps()) and --map specs
  // Flown on the same episodes as the policy: straight, avoider, and optionally oracle (the
  // avoidable fraction: worker/oracle.h; its search costs about as much as the rest of a tier).
  std::vector<std::string> baselines = {"straight", "avoider"};
  // Folder of the planned-set cache (report/set_cache.h); empty: plan every set.
  std::filesystem::path set_cache;
};

const std::vector<std::string>& TierNames();  // T1 .. T8
// The map specs of T4 shipped with the project (boxes files in tests/data/maps/).
std::vector<std::string> DefaultT4Maps();

// The test cities' scenarios that are avoidable under the nominal environment, shared by T3, T6,
// T7 and T8 (planned once; empty until the first of them is built).
struct TestCities {
  std::vector<planner::Scenario> scenarios;
  int64_t checked = 0, unavoidable = 0;
};

// Builds tier `name` (planning its scenarios). Every part keeps the scenarios for which the oracle
// finds a flight to the goal under the part's environment without its variation
// (worker::KeepAvoidable; planned with a quarter more to fill the set). T3, T6, T7 and T8 fly the
// same test-city scenarios: with `test_cities` given, they are planned once into it.
// Throws std::invalid_argument for an unknown name, or T1 outside library mode.
Tier BuildTier(const std::string& name, const TierRequest& request, TestCities* test_cities = nullptr);

// The avoidable scenarios of the validation set (scenarios.validation_maps) under `env`
// (worker::KeepAvoidable), as every test tier keeps them; read from the set cache in `cache_dir`
// (report/set_cache.h) when it holds them, planned by `library` otherwise (empty: always).
std::vector<planner::Scenario> AvoidableValidation(planner::ScenarioLibrary& library, const worker::EnvOptions& env,
                                                   const std::filesystem::path& cache_dir);

// Flies every part of the tier with `policy` (made for `num_envs` envs by `make_policy`) and
// with the baselines on the same episodes: {tier, description, episodes, success_rate, ci95,
// by_place, baselines {straight, avoider}, parts [...]}.
using PolicyFactory = std::function<std::unique_ptr<learner::ActingPolicy>(int num_envs)>;
nlohmann::json EvaluateTier(const Tier& tier, const PolicyFactory& make_policy, int num_envs,
                            int64_t episodes, uint64_t seed,
                            const std::vector<std::string>& baselines = {"straight", "avoider"});

// The tier names a list means: "all" is every tier that applies (T1 only in library mode).
// Throws std::invalid_argument for an unknown name.
std::vector<std::string> ResolveTiers(const std::vector<std::string>& names,
                                      const planner::ScenarioOptions& options);

// Builds and flies `tiers` (sharing the test cities) with the policy `make_policy` makes: one
// object per tier (EvaluateTier).
nlohmann::json EvaluateTiers(const TierRequest& request, const std::vector<std::string>& tiers,
                             const PolicyFactory& make_policy, int num_envs);
// The same with the greedy policy of `checkpoint`.
nlohmann::json EvaluateCheckpointTiers(const std::filesystem::path& checkpoint, const TierRequest& request,
                                       const std::vector<std::string>& tiers, int num_envs);

}  // namespace wingman::report
