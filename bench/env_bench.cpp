// Environment benchmarks (one core): EnvBatch steps per second for E = 1, 64, 1024 environments
// on the planner's training scenarios (city:seed=1, 70 x 70 x 20), without a policy (uniformly
// random actions, drawn beforehand) and with the thesis network's batched forward pass choosing
// greedy actions (fig. 6.3: obs -> 84 -> ReLU -> 32 -> ReLU -> 5; learner/nn/network.h).
// Finished episodes are taken every step, as a worker does. Counter: env_steps_per_s.
//
// args: E, observation (0 = thesis, 1 = sensing, 2 = local, the default), collision (0 = dynamic,
// 1 = path)
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>

#include "learner/nn/network.h"
#include "planner/scenario_generator.h"
#include "worker/env_batch.h"

namespace wingman::worker {
namespace {

std::shared_ptr<const EnvScenarios> Scenarios(int observation, bool path) {
  static std::map<int, std::shared_ptr<const EnvScenarios>> cache;
  static std::vector<planner::Scenario> train = [] {
    planner::ScenarioOptions o;
    o.train_per_place = 20;  // 60 scenarios: three conflict places on the default city
    o.held_out = 0;
    o.held_out_maps.clear();
    planner::ScenarioLibrary library(o, 1);
    return library.Train();
  }();
  auto& set = cache[observation * 2 + path];
  if (!set) {
    EnvOptions e;
    e.observation = observation == 0 ? "thesis" : observation == 1 ? "sensing" : "local";
    e.collision = path ? "path" : "dynamic";
    set = MakeEnvScenarios(train, e);
  }
  return set;
}

void Counters(benchmark::State& state, int num_envs) {
  const double steps = static_cast<double>(state.iterations()) * num_envs;
  state.counters["env_steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
  state.SetItemsProcessed(static_cast<int64_t>(steps));
}

void BM_EnvStep(benchmark::State& state) {
  const int num_envs = static_cast<int>(state.range(0));
  EnvBatch batch(Scenarios(static_cast<int>(state.range(1)), state.range(2) != 0), num_envs, 1);
  batch.Reset();
  constexpr int kPatterns = 64;
  std::mt19937 rng(2);
  std::uniform_int_distribution<int32_t> uniform(0, kNumActions - 1);
  std::vector<int32_t> actions(static_cast<size_t>(kPatterns) * num_envs);  // [64, E]
  for (auto& a : actions) a = uniform(rng);
  int64_t i = 0;
  for (auto _ : state) {
    batch.Step(std::span<const int32_t>(actions.data() + (i++ % kPatterns) * num_envs, num_envs));
    benchmark::DoNotOptimize(batch.reward());
    auto finished = batch.TakeFinished();
    benchmark::DoNotOptimize(finished.data());
  }
  Counters(state, num_envs);
  state.counters["episodes"] = static_cast<double>(batch.counts().episodes());
}
BENCHMARK(BM_EnvStep)
    ->ArgNames({"E", "obs", "path"})
    ->Args({1, 1, 0})
    ->Args({64, 1, 0})
    ->Args({1024, 1, 0})
    ->Args({1024, 0, 0})
    ->Args({1024, 1, 1})
    ->Args({1024, 2, 0})
    ->Args({1024, 2, 1})
    ->MinTime(1.0);

void BM_EnvStepWithPolicy(benchmark::State& state) {
  const int num_envs = static_cast<int>(state.range(0));
  EnvBatch batch(Scenarios(static_cast<int>(state.range(1)), state.range(2) != 0), num_envs, 1);
  batch.Reset();
  learner::nn::QNetwork net(learner::nn::NetworkSpec{batch.obs_dim(),
                                                     kNumActions,
                                                     {84, 32},
                                                     learner::nn::Activation::kReLU,
                                                     learner::nn::Head::kQ});
  net.Initialize(learner::nn::Init::kHe, 3);
  std::vector<int32_t> actions(num_envs);
  for (auto _ : state) {
    const Eigen::Map<const Eigen::MatrixXf> obs(batch.obs(), batch.obs_dim(), num_envs);  // [D, E]
    net.GreedyActions(obs, actions);
    batch.Step(actions);
    auto finished = batch.TakeFinished();
    benchmark::DoNotOptimize(finished.data());
  }
  Counters(state, num_envs);
  state.counters["multiply_adds_per_sample"] =
      static_cast<double>(net.spec().MultiplyAddsPerSample());
}
BENCHMARK(BM_EnvStepWithPolicy)
    ->ArgNames({"E", "obs", "path"})
    ->Args({1, 1, 0})
    ->Args({64, 1, 0})
    ->Args({1024, 1, 0})
    ->Args({1024, 0, 0})
    ->Args({1024, 2, 0})
    ->MinTime(1.0);

}  // namespace
}  // namespace wingman::worker

BENCHMARK_MAIN();
