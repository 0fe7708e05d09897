#include "report/tiers.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <stdexcept>

#include "planner/random.h"
#include "planner/scenario_stream.h"
#include "report/set_cache.h"
#include "report/stats.h"
#include "worker/oracle.h"

namespace wingman::report {
namespace {

namespace fs = std::filesystem;
using planner::Scenario;

// The test sets do not depend on a run's seed, so that every run and algorithm flies the same.
constexpr uint64_t kTestSeed = 7357;

const char* const kPlaces[3] = {"near-start", "middle", "near-goal"};

int PerPlace(int64_t episodes, size_t maps, size_t places) {
  const int64_t slots = static_cast<int64_t>(std::max<size_t>(1, maps * places));
  return static_cast<int>(std::max<int64_t>(1, (episodes + slots - 1) / slots));
}

// Scenarios on each map (all places); a map that cannot hold them is skipped with a warning.
std::vector<Scenario> OnMaps(const std::vector<std::string>& maps, const planner::ScenarioOptions& o,
                             uint64_t seed, planner::ScenarioSet set, int per_place,
                             const std::vector<double>& masters_weights = {}) {
  std::vector<Scenario> out;
  for (const std::string& spec : maps) {
    try {
      for (Scenario& s : planner::GenerateOnMap(spec, o, seed, set, per_place, masters_weights)) {
        s.slave_raw_path = {};
        out.push_back(std::move(s));
      }
    } catch (const planner::ScenarioError& e) {
      spdlog::warn("evaluation map {} left out: {}", spec, e.what());
    }
  }
  return out;
}

std::vector<std::string> TestCityMaps(const planner::ScenarioOptions& o) {
  std::vector<std::string> maps;
  for (int i = 0; i < o.test_cities; ++i) maps.push_back(planner::TestCitySpec(i));
  return maps;
}

// What every cached set of a request is made from (report/set_cache.h); the seed and T4's maps
// are part of it because T4 depends on them (the seed is added for T1 and T2, which depend on it).
std::string SetKeyBase(const TierRequest& r) {
  std::string key = "wingman evaluation set\nbuild " + BuildIdentity() + "\nepisodes " + std::to_string(r.episodes) +
                    "\nmaps";
  for (const std::string& m : r.maps.empty() ? DefaultT4Maps() : r.maps) key += " " + MapKey(m);
  return key + "\nscenarios " + OptionsText(r.scenarios) + "\n";
}

// Planned a little beyond `episodes` so that the avoidable ones still fill the set.
int64_t WithSpare(int64_t episodes) { return episodes + episodes / 4; }

// Scenarios with exactly `masters` masters on the test cities. Some plannings end with fewer
// masters (no further crossing found): the planning repeats on new setups until the set is full.
std::vector<Scenario> WithMasters(const TierRequest& r, int masters, int64_t episodes) {
  std::vector<double> weights(masters, 0.0);
  weights.back() = 1.0;
  const auto maps = TestCityMaps(r.scenarios);
  const int64_t wanted = WithSpare(episodes);
  std::vector<Scenario> out;
  for (uint64_t round = 0; round < 8 && static_cast<int64_t>(out.size()) < wanted; ++round) {
    const int64_t missing = wanted - static_cast<int64_t>(out.size());
    const int per_place = PerPlace(missing * 3 / 2, maps.size(), r.scenarios.places.size());
    for (Scenario& s : OnMaps(maps, r.scenarios, planner::DeriveSeed(kTestSeed + masters, round),
                              planner::ScenarioSet::kHeldOut, per_place, weights)) {
      if (static_cast<int>(s.masters.size()) == masters) out.push_back(std::move(s));
    }
  }
  return out;
}

nlohmann::json Rate(const worker::OutcomeCounts& c) {
  const int64_t n = static_cast<int64_t>(c.episodes());
  const int64_t k = static_cast<int64_t>(c[worker::Outcome::kGoal]);
  nlohmann::json j = {{"episodes", n}};
  if (n > 0) {
    const Interval w = WilsonInterval(k, n);
    j["success_rate"] = w.centre;
    j["ci95"] = {w.lo, w.hi};
  }
  for (int o = 1; o < worker::kNumOutcomes; ++o) j[worker::ToString(static_cast<worker::Outcome>(o))] = c.n[o];
  return j;
}

struct Flown {
  worker::OutcomeCounts all;
  std::array<worker::OutcomeCounts, 3> by_place;
  std::map<std::string, worker::OutcomeCounts> by_map;
};

Flown Fly(learner::ActingPolicy& policy, const TierPart& part, int envs, int64_t episodes,
          uint64_t seed) {
  const EvalReport r = EvaluateScenarios(policy, part.scenarios, part.env, episodes, envs, seed, part.name);
  Flown f{r.counts, r.by_place, {}};
  for (const EpisodeTrace& t : r.episodes_flown) f.by_map[part.scenarios.at(t.scenario).map_id].Add(t.outcome);
  return f;
}

void Add(worker::OutcomeCounts* into, const worker::OutcomeCounts& c) {
  for (int o = 0; o < worker::kNumOutcomes; ++o) into->n[o] += c.n[o];
}

}  // namespace

const std::vector<std::string>& TierNames() {
  static const std::vector<std::string> names = {"T1", "T2", "T3", "T4", "T5", "T6", "T7", "T8"};
  return names;
}

std::vector<std::string> DefaultT4Maps() {
  std::vector<std::string> maps;
#ifdef WINGMAN_SOURCE_DIR
  const fs::path dir = fs::path(WINGMAN_SOURCE_DIR) / "tests" / "data" / "maps" / "unseen";
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".yaml" || e.path().extension() == ".json") maps.push_back("boxes:" + e.path().string());
      if (e.path().extension() == ".bt") maps.push_back("octomap:" + e.path().string());
    }
  }
#endif
  std::sort(maps.begin(), maps.end());
  return maps;
}

std::vector<Scenario> AvoidableValidation(planner::ScenarioLibrary& library, const worker::EnvOptions& env,
                                          const std::filesystem::path& cache_dir) {
  SetCache cache(cache_dir);
  const std::string key = "wingman validation set\nbuild " + BuildIdentity() + "\nseed " +
                          std::to_string(library.seed()) + "\nscenarios " + OptionsText(library.options()) +
                          "\nenv " + OptionsText(env);
  return cache.Get(key, [&] { return KeepAvoidableSet(library.Validation(), env, "validation set"); }).scenarios;
}

Tier BuildTier(const std::string& name, const TierRequest& r, TestCities* cache) {
  const planner::ScenarioOptions& o = r.scenarios;
  const size_t places = o.places.size();
  Tier t;
  t.name = name;
  SetCache disk(r.set_cache);
  const std::string base = SetKeyBase(r);
  // One part; its scenarios are the avoidable ones under the part's environment, planned by
  // `plan` unless the set cache holds them.
  const auto part = [&](std::string part_name, const std::function<std::vector<Scenario>()>& plan,
                        const worker::EnvOptions& env) {
    const std::string seed = name == "T1" || name == "T2" ? "seed " + std::to_string(r.seed) + "\n" : "";
    const CachedSet s = disk.Get(base + seed + "part " + name + "/" + part_name + "\nenv " + OptionsText(env), [&] {
      CachedSet c = KeepAvoidableSet(plan(), env, "tier " + name + " part " + part_name);
      c.scenarios = planner::EvenlySpread(c.scenarios, r.episodes);
      return c;
    });
    TierPart p{std::move(part_name), s.scenarios, env};
    p.checked = s.checked;
    p.unavoidable = s.unavoidable;
    t.parts.push_back(std::move(p));
  };
  const auto one = [&](std::string description, const std::function<std::vector<Scenario>()>& plan) {
    t.description = std::move(description);
    part(name, plan, r.env);
  };
  // The avoidable scenarios of the test cities under the nominal environment, with spares.
  const auto test_cities = [&] {
    TestCities local;
    TestCities& c = cache ? *cache : local;
    if (c.checked == 0) {
      const CachedSet planned = disk.Get(base + "test cities\nenv " + OptionsText(r.env), [&] {
        const auto maps = TestCityMaps(o);
        return KeepAvoidableSet(OnMaps(maps, o, kTestSeed, planner::ScenarioSet::kTrain,
                                       PerPlace(WithSpare(r.episodes), maps.size(), places)),
                                r.env, "test cities");
      });
      c.scenarios = planned.scenarios;
      c.checked = planned.checked;
      c.unavoidable = planned.unavoidable;
    }
    return c;
  };
  // A part flown on the test cities (already checked under the nominal environment).
  const auto on_test_cities = [&](std::string part_name, const worker::EnvOptions& env) {
    const TestCities c = test_cities();
    TierPart p{std::move(part_name), planner::EvenlySpread(c.scenarios, r.episodes), env};
    p.checked = c.checked;
    p.unavoidable = c.unavoidable;
    t.parts.push_back(std::move(p));
  };
  if (name == "T1") {
    if (o.mode != "library") {
      throw std::invalid_argument("tier T1 (new starts on the training setups) needs scenarios.mode = library");
    }
    one("the thesis' test: new starts on the training setups", [&] {
      planner::ScenarioLibrary library(o, r.seed);
      return planner::EvenlySpread(library.HeldOut(), r.episodes);
    });
  } else if (name == "T2") {
    std::vector<std::string> maps = o.train_maps;
    if (o.mode == "stream") {
      maps.clear();
      for (uint64_t k = 0; k < 10; ++k) maps.push_back(planner::StreamCitySpec(r.seed, 0, k));
    }
    one("new setups on training cities", [&] {
      return OnMaps(maps, o, planner::DeriveSeed(r.seed, 0x72), planner::ScenarioSet::kHeldOut,
                    PerPlace(WithSpare(r.episodes), maps.size(), places));
    });
  } else if (name == "T3") {
    t.description = std::to_string(o.test_cities) + " unseen cities of the training styles";
    on_test_cities(name, r.env);
  } else if (name == "T4") {
    const std::vector<std::string> maps = r.maps.empty() ? DefaultT4Maps() : r.maps;
    if (maps.empty()) throw std::invalid_argument("tier T4: no map files (tests/data/maps/ or --map)");
    one("maps of other origins: " + std::to_string(maps.size()) + " files", [&] {
      return OnMaps(maps, o, kTestSeed, planner::ScenarioSet::kTrain, PerPlace(WithSpare(r.episodes), maps.size(), places));
    });
  } else if (name == "T5") {
    t.description = "two and three masters on the unseen cities";
    part("2-masters", [&] { return WithMasters(r, 2, r.episodes); }, r.env);
    part("3-masters", [&] { return WithMasters(r, 3, r.episodes); }, r.env);
  } else if (name == "T6") {
    t.description = "masters at 0.5x and 2x speed, and arriving up to 8 steps early or late";
    worker::EnvOptions slow = r.env, fast = r.env, timing = r.env;
    slow.master_speed_scale = {0.5, 0.5};
    fast.master_speed_scale = {2.0, 2.0};
    timing.timing_jitter = 8.0;
    on_test_cities("speed-0.5x", slow);
    on_test_cities("speed-2x", fast);
    on_test_cities("timing-8", timing);
  } else if (name == "T7") {
    t.description = "noisy sensing of the masters: noise 0.5 / 1 / 2 cells, one-step delay, 10% missed";
    for (double sigma : {0.5, 1.0, 2.0}) {
      worker::EnvOptions e = r.env;
      e.sensing_noise = sigma;
      on_test_cities(sigma == 0.5 ? "noise-0.5" : sigma == 1.0 ? "noise-1" : "noise-2", e);
    }
    worker::EnvOptions delay = r.env, miss = r.env;
    delay.sensing_delay = 1;
    miss.sensing_miss = 0.1;
    on_test_cities("delay-1", delay);
    on_test_cities("miss-0.1", miss);
  } else if (name == "T8") {
    worker::EnvOptions tube = r.env;
    tube.collision = "path";
    t.description = "the thesis' static tube (env.collision = path) on the unseen cities";
    part(name, [&] { return test_cities().scenarios; }, tube);
  } else {
    throw std::invalid_argument("unknown tier '" + name + "' (use T1 .. T8 or all)");
  }
  for (const TierPart& p : t.parts) {
    if (p.scenarios.empty()) throw std::invalid_argument("tier " + name + " part " + p.name + ": no scenarios");
  }
  return t;
}

nlohmann::json EvaluateTier(const Tier& tier, const PolicyFactory& make_policy, int num_envs,
                            int64_t episodes, uint64_t seed, const std::vector<std::string>& baselines) {
  nlohmann::json parts = nlohmann::json::array();
  Flown total;
  std::vector<worker::OutcomeCounts> base_total(baselines.size());
  for (const TierPart& part : tier.parts) {
    const int64_t n = std::min<int64_t>(episodes, static_cast<int64_t>(part.scenarios.size()));
    const int envs = static_cast<int>(std::clamp<int64_t>(num_envs, 1, n));
    auto policy = make_policy(envs);
    const Flown f = Fly(*policy, part, envs, n, seed);
    nlohmann::json j = Rate(f.all);
    j["part"] = part.name;
    j["avoidable_check"] = {{"checked", part.checked}, {"unavoidable", part.unavoidable}};
    for (int p = 0; p < 3; ++p) {
      if (f.by_place[p].episodes()) j["by_place"][kPlaces[p]] = Rate(f.by_place[p]);
      Add(&total.by_place[p], f.by_place[p]);
    }
    for (const auto& [map, counts] : f.by_map) {
      j["by_map"][map] = Rate(counts);
      const auto& s = part.scenarios;
      const auto it = std::find_if(s.begin(), s.end(), [&](const Scenario& x) { return x.map_id == map; });
      if (it != s.end()) {
        j["by_map"][map]["size"] = std::to_string(it->map->nx()) + "x" + std::to_string(it->map->ny()) + "x" +
                                   std::to_string(it->map->nz());
      }
    }
    Add(&total.all, f.all);
    for (size_t b = 0; b < baselines.size(); ++b) {
      auto baseline = MakeBaselinePolicy(baselines[b], policy->obs_dim());
      const Flown fb = Fly(*baseline, part, envs, n, seed);
      j["baselines"][baselines[b]] = Rate(fb.all).value("success_rate", 0.0);
      Add(&base_total[b], fb.all);
    }
    parts.push_back(std::move(j));
  }
  nlohmann::json out = Rate(total.all);
  out["tier"] = tier.name;
  int64_t checked = 0, unavoidable = 0;
  for (const TierPart& p : tier.parts) checked += p.checked, unavoidable += p.unavoidable;
  out["avoidable_check"] = {{"checked", checked}, {"unavoidable", unavoidable}};
  out["description"] = tier.description;
  for (int p = 0; p < 3; ++p) {
    if (total.by_place[p].episodes()) out["by_place"][kPlaces[p]] = Rate(total.by_place[p]);
  }
  for (size_t b = 0; b < baselines.size(); ++b) {
    out["baselines"][baselines[b]] = Rate(base_total[b]).value("success_rate", 0.0);
  }
  out["parts"] = parts;
  return out;
}

std::vector<std::string> ResolveTiers(const std::vector<std::string>& names,
                                      const planner::ScenarioOptions& options) {
  std::vector<std::string> out;
  for (const std::string& n : names) {
    if (n == "all") {
      for (const std::string& t : TierNames()) {
        if (t == "T1" && options.mode != "library") continue;
        if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
      }
      continue;
    }
    if (std::find(TierNames().begin(), TierNames().end(), n) == TierNames().end()) {
      throw std::invalid_argument("unknown tier '" + n + "' (use T1 .. T8 or all)");
    }
    if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
  }
  return out;
}

nlohmann::json EvaluateTiers(const TierRequest& request, const std::vector<std::string>& tiers,
                             const PolicyFactory& make_policy, int num_envs) {
  nlohmann::json out = nlohmann::json::array();
  TestCities test_cities;  // planned and checked once for T3, T6, T7, T8
  for (const std::string& name : tiers) {
    const Tier tier = BuildTier(name, request, &test_cities);
    out.push_back(EvaluateTier(tier, make_policy, num_envs, request.episodes, request.seed + 7777, request.baselines));
    const nlohmann::json& j = out.back();
    spdlog::info("tier {} ({}): success {:.3f} over {} episodes (straight {:.3f}, avoider {:.3f})", name,
                 tier.description, j.value("success_rate", 0.0), j["episodes"].get<int64_t>(),
                 j["baselines"].value("straight", 0.0), j["baselines"].value("avoider", 0.0));
  }
  return out;
}

nlohmann::json EvaluateCheckpointTiers(const std::filesystem::path& checkpoint, const TierRequest& request,
                                       const std::vector<std::string>& tiers, int num_envs) {
  return EvaluateTiers(request, tiers, [&](int envs) { return LoadPolicy(checkpoint, envs); }, num_envs);
}

}  // namespace wingman::report
