// Training-state checkpoints: everything a DQN-family learner needs to continue a run as if it had
// never stopped (docs/checkpoint-format.md, "Training state"): the online and target networks,
// the optimiser's step count and moments, the learner's counters, the sampling RNG, the caller's
// counters (env steps, updates, weights version, episodes, wall time) as JSON and, by config, the
// replay buffer. One file is a list of named sections under one CRC-32, written atomically
// (temporary file, fsync, rename); the newest few are kept, and a reader that finds a file torn or
// corrupt falls back to the one before.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "learner/a3c.h"
#include "learner/nn/checkpoint.h"
#include "learner/ppo.h"
#include "learner/q_learning.h"
#include "learner/replay.h"

namespace wingman::learner {

struct CheckpointOptions {
  int64_t every_updates =
      2000;             // full training-state checkpoint every this many updates (0: stop only)
  double every_s = 60;  // also every this many seconds of learner time (0: by updates only)
  int keep = 3;         // newest state checkpoints kept in RUN/checkpoints
  bool replay = false;  // include the replay buffer (large: 2 obs_dim floats a transition)
  template <class V>
  void Visit(V& v) {
    v.Field("every_updates", every_updates,
            "training-state checkpoint (networks, optimiser, counters, RNG) every this many "
            "updates; one is always written on a clean stop (0: only then)",
            0, 1e12);
    v.Field("every_s", every_s,
            "also write a training-state checkpoint every this many seconds (0: by updates "
            "only; an on-policy learner makes few updates: PPO about 250 per million env steps)",
            0, 1e9);
    v.Field("keep", keep, "newest training-state checkpoints kept", 1, 1000);
    v.Field("replay", replay,
            "include the replay buffer in training-state checkpoints (off: a resumed learner "
            "refills it from the workers before updating again)");
  }
};

inline constexpr uint32_t kStateVersion = 1;

// Named byte sections under one CRC-32:
//   magic "WNGMSTA\0", u32 version, u32 section count S,
//   S x (u32 name length, name, u64 size, bytes), u32 CRC-32 of every byte before it.
class StateFile {
 public:
  void Put(const std::string& name, std::string bytes);
  bool Has(const std::string& name) const;
  // Throws nn::CheckpointError naming the file when the section is missing.
  const std::string& Get(const std::string& name) const;
  std::string Encode() const;
  // Throws nn::CheckpointError (naming `source`, the offset and the problem) on a bad magic,
  // version, length, duplicate section, trailing bytes or CRC.
  static StateFile Decode(const std::string& bytes, const std::string& source);
  static StateFile Read(const std::filesystem::path& path);
  const std::string& source() const { return source_; }
  const std::vector<std::pair<std::string, std::string>>& sections() const { return sections_; }

 private:
  std::vector<std::pair<std::string, std::string>> sections_;
  std::string source_;
};

// Sections "online", "target" (float32 parameters), "optimizer" (i64 t, u64 P, m [P], v [P]),
// "learner" (u64 updates, u64 rejected batches), and the architecture inside "meta".
void PutQLearner(const QLearner& learner, StateFile* file);
// Throws nn::CheckpointError when the file is of another architecture or a section does not fit.
void RestoreQLearner(const StateFile& file, QLearner* learner);

// The on-policy learners: sections "learner.architecture", "learner.name" (a3c / ppo), "online"
// (float32 parameters), "optimizer" (as above), "learner.counters" (u64 version, u64 rejected,
// and for PPO u64 stale, u64 max stale lag) and for PPO "rng.minibatch" (its shuffling RNG).
// A PPO learner's queue of segments is not saved: a resumed one gathers a new batch.
void PutA3cLearner(const A3cLearner& learner, StateFile* file);
void PutPpoLearner(const PpoLearner& learner, StateFile* file);
// Throw nn::CheckpointError when the file is of another architecture, learner, or a section does
// not fit.
void RestoreA3cLearner(const StateFile& file, A3cLearner* learner);
void RestorePpoLearner(const StateFile& file, PpoLearner* learner);

// An RNG in its standard text form, under `name`.
void PutRng(const std::string& name, const std::mt19937_64& rng, StateFile* file);
void RestoreRng(const StateFile& file, const std::string& name, std::mt19937_64* rng);

void PutReplay(const ReplayBuffer& replay, StateFile* file);
void RestoreReplay(const StateFile& file, int32_t num_actions, ReplayBuffer* replay);

// A run's state checkpoints: DIR/state-<updates, 12 digits>.wstate.
std::filesystem::path StatePath(const std::filesystem::path& dir, uint64_t updates);
// Writes atomically and then removes all but the newest `keep`; returns the file written.
std::filesystem::path WriteStateCheckpoint(const std::filesystem::path& dir, uint64_t updates,
                                           const StateFile& file, int keep);
// The state checkpoints in `dir`, newest (most updates) first.
std::vector<std::filesystem::path> ListStateCheckpoints(const std::filesystem::path& dir);

struct FoundState {
  std::filesystem::path path;
  StateFile file;
  std::vector<std::string> skipped;  // why each newer file was not used
};
// The newest checkpoint that reads back whole; newer unreadable ones are listed in `skipped`.
// nullopt (with every reason in *skipped) when there is none.
std::optional<FoundState> FindLatestState(const std::filesystem::path& dir,
                                          std::vector<std::string>* skipped);

// Removes the temporary files (NAME.tmp.PID) a process killed while writing left in `dir`;
// returns how many.
int RemoveStaleTemporaries(const std::filesystem::path& dir);

}  // namespace wingman::learner
