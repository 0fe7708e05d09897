#include "transport/learner_resume.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "common/config.h"
#include "common/run_record.h"
#include "learner/nn/checkpoint.h"

namespace wingman::transport {

nlohmann::json ReadStateMeta(const learner::StateFile& file) {
  try {
    nlohmann::json meta = nlohmann::json::parse(file.Get("meta"));
    for (const char* key : {"env_steps", "updates", "version", "episodes", "received"}) {
      if (!meta.at(key).is_number_unsigned()) throw std::invalid_argument(key);
    }
    if (!meta.at("wall_s").is_number() || !meta.at("run_id").is_string())
      throw std::invalid_argument("wall_s/run_id");
    return meta;
  } catch (const std::exception& e) {
    throw ConfigError("checkpoint '" + file.source() + "': bad 'meta' section (" + e.what() + ")");
  }
}

Resumed ResumeTrainer(const RunDir& dir, const learner::CheckpointOptions& checkpoint,
                      uint64_t updates_per_version, std::string* run_id, const RestoreState& restore) {
  Resumed out;
  const int stale = learner::RemoveStaleTemporaries(dir.checkpoints_dir());
  std::vector<std::string> skipped;
  auto found = learner::FindLatestState(dir.checkpoints_dir(), &skipped);
  for (const std::string& why : skipped) spdlog::warn("resume: skipped {}", why);
  out.record = {{"type", kResumeRecord}, {"stale_temporaries", stale}, {"skipped", skipped}};
  if (!found) {
    if (!skipped.empty()) {
      throw ConfigError("--resume " + dir.root().string() +
                        ": no readable training-state checkpoint (" + skipped.front() + ")");
    }
    spdlog::warn("resume: {} has no training-state checkpoint yet: starting from the beginning",
                 dir.checkpoints_dir().string());
    out.record["checkpoint"] = nullptr;
    return out;
  }
  const nlohmann::json meta = ReadStateMeta(found->file);
  if (run_id->empty()) *run_id = meta["run_id"].get<std::string>();
  if (*run_id != meta["run_id"].get<std::string>()) {
    throw ConfigError("--run-id " + *run_id + ": checkpoint '" + found->path.string() +
                      "' belongs to run " + meta["run_id"].get<std::string>());
  }
  auto& c = out.counters;
  c.env_steps = meta["env_steps"], c.updates = meta["updates"], c.episodes = meta["episodes"];
  c.wall_s = meta["wall_s"];
  // Workers may hold versions published after this checkpoint (at most one state interval's
  // worth; checkpoint.every_s only adds checkpoints): continue above them, so that they take the
  // resumed learner's weights at once.
  const uint64_t every = checkpoint.every_updates > 0
                             ? static_cast<uint64_t>(checkpoint.every_updates)
                             : c.updates;
  c.version = meta["version"].get<uint64_t>() + every / std::max<uint64_t>(1, updates_per_version) + 2;
  bool replay = false;
  try {
    replay = restore(found->file, meta, c.version);
  } catch (const learner::nn::CheckpointError& e) {
    throw ConfigError(e.what());
  }
  out.record.update({{"checkpoint", found->path.string()},
                     {"env_steps", c.env_steps},
                     {"updates", c.updates},
                     {"episodes", c.episodes},
                     {"wall_s", c.wall_s},
                     {"version", c.version},
                     {"replay_restored", replay}});
  spdlog::info("resumed from {}: {} env steps, {} updates, {} episodes, version {}, replay {}",
               found->path.string(), c.env_steps, c.updates, c.episodes, c.version,
               replay ? "restored" : "refilled from the workers (or none)");
  return out;
}

void SetStateCheckpoints(const RunDir& dir, const learner::CheckpointOptions& checkpoint,
                         const Resumed& resumed, LearnerServiceOptions* o,
                         std::function<learner::StateFile(const LearnerCounters&)> save) {
  o->resume = resumed.counters;
  o->state_every = static_cast<uint64_t>(checkpoint.every_updates);
  o->state_every_s = checkpoint.every_s;
  o->save_state = [&dir, &checkpoint, save = std::move(save)](const LearnerCounters& c) {
    learner::WriteStateCheckpoint(dir.checkpoints_dir(), c.updates, save(c), checkpoint.keep);
  };
}

}  // namespace wingman::transport
