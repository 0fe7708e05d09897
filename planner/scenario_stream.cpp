#include "planner/scenario_stream.h"

#include <string>

namespace wingman::planner {

std::vector<Scenario> GenerateOnMap(const std::string& map_spec, const ScenarioOptions& options,
                                    uint64_t seed, ScenarioSet set, int per_place,
                                    const std::vector<double>& masters_weights) {
  std::vector<Scenario> out;
  for (const std::string& name : options.places) {
    ConflictPlace place;
    ParseConflictPlace(name, &place);
    for (Scenario& s : GenerateScenarios(map_spec, place, per_place, options, seed, set, masters_weights)) {
      out.push_back(std::move(s));
    }
  }
  return out;
}

std::vector<Scenario> PlanStreamCity(const ScenarioOptions& options, uint64_t seed, uint64_t stream,
                                     uint64_t index) {
  const int per_place = options.stream_setups_per_place * options.starts_per_setup;
  for (uint64_t retry = 0;; ++retry) {
    const std::string spec = StreamCitySpec(seed, stream, index + (retry << 40));
    try {
      std::vector<Scenario> city = GenerateOnMap(spec, options, seed, ScenarioSet::kTrain, per_place,
                                                 options.masters_weights);
      for (Scenario& s : city) s.slave_raw_path = {};  // only plots draw it
      return city;
    } catch (const ScenarioError&) {
      if (retry >= 16) throw;
    }
  }
}

}  // namespace wingman::planner
