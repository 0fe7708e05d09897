// RUN/summary.json of a launch: the learner's result (RUN/learner.json) with what the launcher
// saw (restarts, wall time, shared-memory leftovers cleaned). times_stalled: how often the learner
// found a worker stalled (transport/learner_inbox.h); stall_restarts: the worker restarts the
// launcher made for it (launch/stall_watch.h).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "launch/supervisor.h"

namespace wingman::launch {

struct RunFacts {
  std::string algo;
  uint32_t workers = 0;
  uint32_t envs_per_worker = 0;
  double wall_s = 0;
  bool stopped_by_signal = false;  // stop_reason "signal" instead of the learner's
  bool secure = false;
  std::string run_id;
};

// A field missing from `learner_json` is null in the summary, except stop_reason: without
// stopped_by_signal, a learner_json without it throws nlohmann::json::type_error.
nlohmann::json MakeRunSummary(const RunFacts& facts, const Summary& supervised,
                              nlohmann::json learner_json);

}  // namespace wingman::launch
