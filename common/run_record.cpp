#include "common/run_record.h"

namespace wingman {

nlohmann::json LearnerRecord(const LearnerRecordFields& f,
                             const std::vector<std::pair<std::string, double>>& train) {
  nlohmann::json rec = {{"type", kLearnerRecord},
                        {"wall_s", f.wall_s},
                        {"env_steps", f.env_steps},
                        {"updates", f.updates},
                        {"episodes", f.episodes},
                        {"env_steps_per_s", f.env_steps_per_s},
                        {"updates_per_s", f.updates_per_s},
                        {"train_success_rate", f.train_success_rate}};
  nlohmann::json& t = rec["train"] = nlohmann::json::object();
  for (const auto& [name, value] : train) t[name] = value;
  return rec;
}

nlohmann::json EvalRecord(const std::string& kind, double wall_s, int64_t env_steps,
                          int64_t updates, nlohmann::json eval) {
  return {{"type", kEvalRecord}, {"kind", kind},       {"wall_s", wall_s},
          {"env_steps", env_steps}, {"updates", updates}, {"eval", std::move(eval)}};
}

}  // namespace wingman
