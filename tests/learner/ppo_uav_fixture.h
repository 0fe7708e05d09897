// The fixed small scenario set of the DDQN learning test (uav_learning_test.cpp:
// ScenarioOptions::Small(), 30 training scenarios, 30 held-out starts) for the on-policy learning
// tests, trained and evaluated through the pieces `wingman train --algo a2c|ppo` uses.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>

#include "learner/train_config.h"
#include "worker/training_feed.h"
#include "worker/training_scenarios.h"

namespace wingman::app::testing {

inline AppConfig SmallSetConfig(const std::string& algo, const std::string& observation) {
  AppConfig config;
  config.seed = 1;
  config.scenarios = planner::ScenarioOptions::Small();
  config.scenarios.train_per_place = 10;  // as the DDQN learning test
  config.scenarios.held_out = 30;
  config.scenarios.starts_per_setup = 5;
  config.env.observation = observation;
  config.randomize = worker::TrainingVariation::None();
  config.train.algo = algo;
  config.train.envs = 16;
  config.eval.set = "held_out";
  config.eval.tiers = {};
  config.eval.episodes = 30;
  return config;
}

// The fixed scenario set of the learning tests: the default scenario library on
// its one training city (300 training scenarios: 100 per conflict place, 25 starts per master
// path and goal) and 200 held-out starts on the same setups, disjoint from the training starts;
// no held-out maps; the 14-value sensing observation and no training variation (the conditions
// these tests were tuned in: they check the algorithms, tests/learner/generalisation_test.cpp
// checks generalisation). Everything else is the default config.
inline AppConfig LearningSetConfig(const std::string& algo) {
  AppConfig config;
  config.seed = 1;
  config.scenarios.mode = "library";
  config.env.observation = "sensing";
  config.randomize = worker::TrainingVariation::None();
  config.scenarios.train_per_place = 100;  // fixed here (the default is 250)
  config.scenarios.held_out = 200;
  config.scenarios.held_out_maps = {};
  config.train.algo = algo;
  config.train.envs = 16;
  config.eval.set = "held_out";
  config.eval.tiers = {};
  config.eval.episodes = 200;
  return config;
}

struct Outcome {
  learner::EvalResult before, after;
  learner::OnPolicyResult result;
};

inline Outcome TrainAndEvaluate(const AppConfig& config) {
  planner::ScenarioLibrary library(ScenarioOptionsOf(config), config.seed);
  auto train_set = worker::MakeScenarioSet(library, config, "train");
  auto held_out = worker::MakeScenarioSet(library, config, "held_out");
  worker::EnvBatch eval_env(held_out, std::min(config.eval.envs, config.eval.episodes),
                            config.seed + 1000003, worker::ScenarioOrder::kCycle);
  const learner::OnPolicyConfig c = learner::OnPolicyConfigOf(config);
  Outcome out;
  learner::nn::ActorCritic untrained(
      learner::OnPolicySpec(c, eval_env.obs_dim(), eval_env.num_actions()));
  untrained.Initialize(learner::nn::Init::kOrthogonal, 99);
  learner::GreedyActorCriticPolicy untrained_greedy(untrained, eval_env.num_envs());
  out.before = learner::Evaluate(untrained_greedy, eval_env, config.eval.episodes);
  out.result = learner::TrainOnPolicy(c, worker::TrainEnvFactory(std::make_shared<worker::ScenarioFeed>(train_set)), nullptr, config.seed);
  learner::GreedyActorCriticPolicy trained_greedy(*out.result.policy, eval_env.num_envs());
  out.after = learner::Evaluate(trained_greedy, eval_env, config.eval.episodes);
  std::printf("%s %s: untrained %s\n  trained (%ld steps, %ld updates, %.1f s): %s\n",
              config.train.algo.c_str(), out.result.policy->spec().ToString().c_str(),
              out.before.ToJson().dump().c_str(), static_cast<long>(out.result.progress.env_steps),
              static_cast<long>(out.result.progress.updates), out.result.progress.wall_s,
              out.after.ToJson().dump().c_str());
  return out;
}

}  // namespace wingman::app::testing
