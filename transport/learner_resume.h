// `wingman learner --resume RUN_DIR`, for both families: finds the run's newest readable
// training-state checkpoint (learner/learner_state.h), checks that it belongs to this run, hands
// it to the trainer and returns the learner service's counters to continue from.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "common/run_dir.h"
#include "learner/learner_state.h"
#include "transport/learner_service.h"

namespace wingman::transport {

// The counters of a state checkpoint's "meta" section; throws ConfigError naming the file.
nlohmann::json ReadStateMeta(const learner::StateFile& file);

struct Resumed {
  LearnerCounters counters;
  nlohmann::json record;  // the "resume" record of metrics.jsonl
};

// Restores the trainer from a state file: (file, meta, weights version to continue at) ->
// whether the replay buffer came back too. Throws nn::CheckpointError when the file does not fit.
using RestoreState =
    std::function<bool(const learner::StateFile&, const nlohmann::json&, uint64_t)>;

// Finds the newest readable state checkpoint of the run, restores the trainer from it and returns
// the counters to continue from (all zero, with a warning, when the run has none yet). The
// learner publishes a weights version every `updates_per_version` updates.
Resumed ResumeTrainer(const RunDir& dir, const learner::CheckpointOptions& checkpoint,
                      uint64_t updates_per_version, std::string* run_id, const RestoreState& restore);

// The learner service's training-state options, for both families: continue from `resumed`;
// a state checkpoint every checkpoint.every_updates updates, every checkpoint.every_s seconds and
// on every stop, made by `save` (the trainer's SaveState) and written into the run's folder.
// `dir` and `checkpoint` must outlive the service.
void SetStateCheckpoints(const RunDir& dir, const learner::CheckpointOptions& checkpoint,
                         const Resumed& resumed, LearnerServiceOptions* o,
                         std::function<learner::StateFile(const LearnerCounters&)> save);

}  // namespace wingman::transport
