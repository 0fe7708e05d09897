// The learner's sections of the config tree, as its trainers take them, and the metadata of the
// on-policy family's network checkpoints.
#pragma once

#include <string>

#include "common/app_config.h"
#include "learner/on_policy_trainer.h"
#include "learner/trainer.h"

namespace wingman::learner {

// a2c, a3c and ppo: the on-policy family (the others are the DQN family).
bool IsOnPolicyAlgo(const std::string& algo);

DqnTrainConfig DqnTrainConfigOf(const AppConfig& config);
OnPolicyConfig OnPolicyConfigOf(const AppConfig& config);

// The metadata of an actor-critic checkpoint (checkpoints/*.wnet) at progress `p`.
std::string OnPolicyCheckpointMetadata(const AppConfig& config, const TrainProgress& p);

}  // namespace wingman::learner
