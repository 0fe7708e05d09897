// The planner's configuration sections (assembled in app/app_config.h):
//   map:       MapOptions (maps.h)
//   planner:   PlannerOptions: fm2 (Fm2Options, fm2.h) and smooth (SmootherOptions, smoother.h)
//   scenarios: ScenarioOptions (scenario_generator.h)
#pragma once

#include "planner/fm2.h"
#include "planner/maps.h"
#include "planner/smoother.h"

namespace wingman::planner {

struct PlannerOptions {
  Fm2Options fm2;
  SmootherOptions smooth;
  bool smoothing = true;  // smooth FM² paths with Ceres

  template <class V>
  void Visit(V& v) {
    v.Field("smoothing", smoothing, "smooth FM² paths with Ceres");
    v.Section("fm2", fm2);
    v.Section("smooth", smooth);
  }
};

}  // namespace wingman::planner
