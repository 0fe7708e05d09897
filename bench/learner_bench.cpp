// Learner benchmarks (one core): a full Double DQN update of the thesis network (fig. 6.3:
// obs -> 84 -> ReLU -> 32 -> ReLU -> 5 actions), batch 32, Adam, Huber loss, gradient clipping
// and the soft target update (tau = 0.001, every step): the same update as bench/peers/torch_ddqn.py.
// Counters: updates_per_s. Also the batched forward pass (acting) and replay sampling.
#include <benchmark/benchmark.h>

#include <random>

#include "learner/double_dqn.h"
#include "learner/replay.h"

namespace wingman::learner {
namespace {

nn::NetworkSpec ThesisSpec(int obs_dim, nn::Head head = nn::Head::kQ) {
  return nn::NetworkSpec{obs_dim, 5, {84, 32}, nn::Activation::kReLU, head};
}

Batch RandomBatch(int obs_dim, int B, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_int_distribution<int> a(0, 4);
  Batch b;
  b.Resize(obs_dim, B);
  for (Eigen::Index k = 0; k < b.states.size(); ++k) b.states.data()[k] = n(rng);
  for (int j = 0; j < B; ++j) {
    b.actions[j] = a(rng);
    b.rewards[j] = n(rng);
    b.terminal[j] = (j % 10 == 0) ? 1.0f : 0.0f;
    b.nsteps[j] = 1;
  }
  b.weights.setOnes();
  return b;
}

// args: obs_dim, head (0 = q, 1 = dueling)
void BM_DdqnUpdate(benchmark::State& state) {
  const int obs_dim = static_cast<int>(state.range(0));
  const auto head = state.range(1) ? nn::Head::kDueling : nn::Head::kQ;
  DqnOptions o;  // table 4.1: gamma 0.95, batch 32, tau 0.001 every update; Adam, Huber
  DoubleDqn ddqn(o, ThesisSpec(obs_dim, head), nn::Init::kHe, 1);
  const Batch batch = RandomBatch(obs_dim, o.batch_size, 2);
  for (auto _ : state) {
    auto m = ddqn.Update(batch);
    benchmark::DoNotOptimize(m);
  }
  state.counters["updates_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["params"] = static_cast<double>(ddqn.online().parameter_count());
}
BENCHMARK(BM_DdqnUpdate)->Args({14, 0})->Args({3, 0})->Args({14, 1})->MinTime(1.0);

// Sampling a batch of 32 from a full replay of 1e6 transitions, then updating (the learner loop).
void BM_DdqnSampleAndUpdate(benchmark::State& state) {
  const int obs_dim = 14;
  ReplayOptions ro;
  ro.capacity = 1000000;
  ro.prioritized = state.range(0) != 0;
  ReplayBuffer replay(obs_dim, ro);
  std::mt19937_64 rng(3);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<float> s(obs_dim), s2(obs_dim);
  for (int i = 0; i < 1000000; ++i) {
    for (int k = 0; k < obs_dim; ++k) s[k] = n(rng), s2[k] = n(rng);
    replay.Add(s, i % 5, n(rng), s2, i % 50 == 0);
  }
  DqnOptions o;
  DoubleDqn ddqn(o, ThesisSpec(obs_dim), nn::Init::kHe, 1);
  Batch batch;
  for (auto _ : state) {
    replay.Sample(o.batch_size, 0.4, rng, &batch);
    auto m = ddqn.Update(batch);
    if (replay.prioritized()) replay.UpdatePriorities(batch.indices, ddqn.td_abs());
    benchmark::DoNotOptimize(m);
  }
  state.counters["updates_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["replay_MB"] = static_cast<double>(replay.memory_bytes()) / 1e6;
}
BENCHMARK(BM_DdqnSampleAndUpdate)->Arg(0)->Arg(1)->MinTime(1.0);

// Batched greedy acting: Q(s, .) and argmax for E observations (what a worker does per step).
void BM_GreedyActions(benchmark::State& state) {
  const int obs_dim = 14;
  const int E = static_cast<int>(state.range(0));
  nn::QNetwork net(ThesisSpec(obs_dim));
  net.Initialize(nn::Init::kHe, 1);
  Eigen::MatrixXf obs = Eigen::MatrixXf::Random(obs_dim, E);
  std::vector<int32_t> actions(E);
  for (auto _ : state) {
    net.GreedyActions(obs, actions);
    benchmark::DoNotOptimize(actions.data());
  }
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * E, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GreedyActions)->Arg(1)->Arg(64)->Arg(1024);

}  // namespace
}  // namespace wingman::learner

BENCHMARK_MAIN();
