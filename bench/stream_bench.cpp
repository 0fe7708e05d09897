// The scenario stream's planning cost (planner/scenario_stream.h): training cities planned one
// after the other on one thread, as a worker's background thread plans them, with the default
// scenario options (or --set-like KEY=VALUE overrides of the scenarios section). Prints one JSON
// object: cities, scenarios, seconds, scenarios_per_s (per core: one thread), and per city size.
//
//   build/bench/wingman_bench_stream [--cities N] [starts_per_setup=K ...]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "common/config.h"
#include "planner/planner_options.h"
#include "planner/scenario_stream.h"

int main(int argc, char** argv) {
  using namespace wingman;
  int cities = 8;
  std::vector<std::string> sets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cities" && i + 1 < argc) {
      cities = std::atoi(argv[++i]);
    } else {
      sets.push_back(a);
    }
  }
  planner::ScenarioOptions o = ResolveConfig<planner::ScenarioOptions>("", sets);
  planner::MapOptions map;
  planner::PlannerOptions planner;
  o.Use(map, planner.fm2, planner.smooth);
  std::map<std::string, std::pair<int64_t, double>> by_size;  // "NxNxN" -> (scenarios, seconds)
  std::map<int, int64_t> masters;  // masters per scenario -> scenarios
  int64_t total = 0;
  double seconds = 0;
  for (int k = 0; k < cities; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto city = planner::PlanStreamCity(o, 1, 0, static_cast<uint64_t>(k));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& sc : city) ++masters[static_cast<int>(sc.masters.size())];
    const auto& m = *city.front().map;
    const std::string size = std::to_string(m.nx()) + "x" + std::to_string(m.ny()) + "x" + std::to_string(m.nz());
    by_size[size].first += static_cast<int64_t>(city.size());
    by_size[size].second += s;
    total += static_cast<int64_t>(city.size());
    seconds += s;
    std::fprintf(stderr, "city %d %s: %zu scenarios in %.2f s\n", k, size.c_str(), city.size(), s);
  }
  nlohmann::json j = {{"cities", cities}, {"scenarios", total}, {"seconds", seconds},
                      {"scenarios_per_s", total / seconds}};
  for (const auto& [n, c] : masters) j["masters"][std::to_string(n)] = c;
  for (const auto& [size, v] : by_size) j["by_size"][size] = {{"scenarios", v.first}, {"seconds", v.second}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}
