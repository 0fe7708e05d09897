#include "learner/train_config.h"

#include <nlohmann/json.hpp>

namespace wingman::learner {

bool IsOnPolicyAlgo(const std::string& algo) {
  return algo == "a2c" || algo == "a3c" || algo == "ppo";
}

DqnTrainConfig DqnTrainConfigOf(const AppConfig& config) {
  DqnTrainConfig c;
  c.network = config.network;
  c.dqn = config.dqn;
  c.replay = config.replay;
  c.exploration = config.explore;
  c.train = config.train;
  c.eval = config.eval;
  return c;
}

OnPolicyConfig OnPolicyConfigOf(const AppConfig& config) {
  OnPolicyConfig c;
  c.algo = config.train.algo;
  c.a3c = config.a3c;
  c.ppo = config.ppo;
  c.train = config.train;
  c.eval = config.eval;
  return c;
}

std::string OnPolicyCheckpointMetadata(const AppConfig& config, const TrainProgress& p) {
  return nlohmann::json{{"algo", config.train.algo},
                        {"env_steps", p.env_steps},
                        {"updates", p.updates},
                        {"observation", config.env.observation},
                        {"collision", config.env.collision},
                        {"seed", config.seed}}
      .dump();
}

}  // namespace wingman::learner
