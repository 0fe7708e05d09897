// The network of the best periodic validation evaluation of a run, kept beside the final one (as
// Stable-Baselines3's EvalCallback keeps best_model): <checkpoints>/best.wnet with its score in
// best.json. Off-policy learners in particular can lose success late in training; choosing the
// checkpoint by the validation set (never by a test set) keeps the best one for the test tiers.
// best.json survives a learner restart, so a resumed run only replaces a better score.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>

namespace wingman::learner {

class BestCheckpoint {
 public:
  // `dir`: the run's checkpoints folder; reads dir/best.json if present.
  explicit BestCheckpoint(std::filesystem::path dir);

  // When `success` is higher than every earlier offer, `save` writes the network to file() and
  // best.json is updated; returns true then.
  bool Offer(double success, const std::function<void(const std::filesystem::path&)>& save);

  double best() const { return best_; }  // -1 before the first offer
  std::filesystem::path file() const { return dir_ / "best.wnet"; }

 private:
  std::filesystem::path dir_;
  double best_ = -1.0;
};

}  // namespace wingman::learner
