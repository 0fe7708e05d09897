// Learner benchmarks (one core): a full Double DQN update of the thesis network (fig. 6.3:
// obs -> 84 -> ReLU -> 32 -> ReLU -> 5 actions), batch 32, Adam, Huber loss, gradient clipping
// and the soft target update (tau = 0.001, every step): the same update as bench/peers/torch_ddqn.py.
// Counters: updates_per_s. Also the batched forward pass (acting) and replay sampling.
#include <benchmark/benchmark.h>

#include <random>

#include "learner/double_dqn.h"
#include "learner/ppo.h"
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

// PPO update throughput: one epoch over a batch of T = 128 steps of E = 16 envs (2048
// samples) in 4 shuffled mini-batches of 512 -- per mini-batch: gather, forward, clipped loss
// (eq. 4.8) + value loss + entropy, backward, gradient clip 0.5, Adam -- plus the batch
// preparation (bootstrap values, GAE). Network: shared trunk obs -> 64 -> tanh -> 64 -> tanh ->
// (5 logits, V), CleanRL's ppo.py; the same update as bench/peers/torch_ppo.py.
// args: obs_dim, lstm units (0: feed-forward; recurrent mini-batches are 4 of 4 sequences).
RolloutSegment RandomSegment(int obs_dim, int T, int E, int state_dim, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_int_distribution<int> a(0, 4);
  RolloutSegment s;
  s.obs_dim = obs_dim;
  s.steps = T;
  s.envs = E;
  const size_t N = static_cast<size_t>(T) * E;
  for (size_t i = 0; i < N * obs_dim; ++i) s.obs.push_back(n(rng));
  for (size_t i = 0; i < N; ++i) {
    s.actions.push_back(a(rng));
    s.rewards.push_back(n(rng));
    s.terminal.push_back(i % 97 == 0);
    s.truncated.push_back(0);
    s.behaviour_logp.push_back(-1.6f + 0.1f * n(rng));
    s.values.push_back(n(rng));
  }
  for (int i = 0; i < E * obs_dim; ++i) s.bootstrap_obs.push_back(n(rng));
  s.initial_state.assign(static_cast<size_t>(E) * state_dim, 0.0f);
  return s;
}

void BM_PpoEpoch(benchmark::State& state) {
  const int obs_dim = static_cast<int>(state.range(0)), lstm = static_cast<int>(state.range(1));
  const int T = 128, E = 16;
  PpoOptions o;  // clip 0.2, value 0.5, entropy 0.01, Adam 2.5e-4, grad clip 0.5, adv. norm.
  o.epochs = 1;
  o.minibatches = 4;
  o.network.hidden = {64, 64};
  o.network.memory = lstm > 0 ? "lstm" : "none";
  o.network.lstm_size = lstm > 0 ? lstm : 64;
  const auto spec = nn::ActorCriticSpec::From(o.network, obs_dim, 5);
  PpoLearner ppo(o, spec, 1);
  RolloutSegment seg = RandomSegment(obs_dim, T, E, spec.state_dim(), 2);
  for (auto _ : state) {
    seg.policy_version = ppo.version();
    ppo.Add(seg);
    auto m = ppo.Update();
    benchmark::DoNotOptimize(m);
  }
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * T * E, benchmark::Counter::kIsRate);
  state.counters["params"] = static_cast<double>(spec.ParameterCount());
}
BENCHMARK(BM_PpoEpoch)->Args({14, 0})->Args({3, 0})->Args({3, 64})->MinTime(1.0);

}  // namespace
}  // namespace wingman::learner

BENCHMARK_MAIN();
