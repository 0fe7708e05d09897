#include "learner/best_checkpoint.h"

#include <nlohmann/json.hpp>

#include <fstream>

#include "common/run_dir.h"

namespace wingman::learner {

BestCheckpoint::BestCheckpoint(std::filesystem::path dir) : dir_(std::move(dir)) {
  std::ifstream in(dir_ / "best.json");
  if (!in || !std::filesystem::exists(file())) return;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_object() && j.contains("success_rate") && j["success_rate"].is_number()) {
    best_ = j["success_rate"].get<double>();
  }
}

bool BestCheckpoint::Offer(double success, const std::function<void(const std::filesystem::path&)>& save) {
  if (!(success > best_)) return false;
  std::filesystem::create_directories(dir_);
  save(file());
  best_ = success;
  WriteFileAtomic(dir_ / "best.json",
                  nlohmann::json{{"success_rate", success}, {"file", "best.wnet"}}.dump(2) + "\n");
  return true;
}

}  // namespace wingman::learner
