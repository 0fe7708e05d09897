// Learner benchmarks (one core): a full Double DQN update of the thesis network (fig. 6.3:
// obs -> 84 -> ReLU -> 32 -> ReLU -> 5 actions), batch 32, Adam, Huber loss, gradient clipping
// and the soft target update (tau = 0.001, every step): the same update as
// bench/peers/torch_ddqn.py. Counters: updates_per_s. Also the batched forward pass (acting) and
// replay sampling, and the DDS learner's update with the defaults (BM_LearnerDefaultUpdate).
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "learner/double_dqn.h"
#include "learner/ppo.h"
#include "learner/replay.h"
#include "learner/trainer.h"
#include "transport/transport.h"
#include "worker/env_options.h"
#include "worker/observation.h"
#include "worker/uav_env.h"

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

// ---- the DDS learner's update with the defaults ------------------------------------------------
// `wingman learner` (app/cmd_learner.cpp, DqnTrainer::Update) samples train.algo's batch from its
// replay and updates; its objects come from the config sections network, dqn, replay and train,
// whose defaults are those of the structs below (`wingman train --print-config`): the wingman
// network (128-128 ReLU) on the local observation (50 values), Double DQN, batch 32, Adam, Huber,
// soft target update tau 0.001 every update, and a uniform replay of 1,000,000 3-step
// transitions. Only the network preset is set here, so the update is the learner's by
// construction. Rates are per CPU second of the one thread, like every benchmark in this file.

int ObservationDim(const std::string& observation) {
  if (observation == "thesis") return worker::kThesisObsDim;
  if (observation == "sensing") return worker::kSensingObsDim;
  if (observation == "local") return worker::kLocalObsDim;
  throw std::invalid_argument("learner bench: unknown env.observation '" + observation + "'");
}

// A replay of the default capacity, full, filled as the DDS learner fills it: batches of
// transport.batch_transitions n-step transitions (m = 1..n) of random observations. Built once
// (400 MB with the defaults) and shared by every run of the benchmark.
ReplayBuffer& FullDefaultReplay() {
  static std::unique_ptr<ReplayBuffer> replay;
  if (replay) return *replay;
  const DqnTrainConfig config;
  const int obs_dim = ObservationDim(worker::EnvOptions{}.observation);
  replay = std::make_unique<ReplayBuffer>(obs_dim, config.replay);
  const uint32_t count = transport::TransportOptions{}.batch_transitions;
  std::mt19937_64 rng(5);
  std::normal_distribution<float> n(0.0f, 1.0f);
  TransitionBatch b;
  b.obs_dim = static_cast<uint32_t>(obs_dim);
  b.count = count;
  b.obs.resize(size_t{count} * obs_dim);
  b.next_obs.resize(b.obs.size());
  b.actions.resize(count);
  b.rewards.resize(count);
  b.terminal.resize(count);
  b.truncated.assign(count, 0);
  b.steps.resize(count);
  for (int64_t i = 0; i < replay->capacity(); i += count) {
    for (float& x : b.obs) x = n(rng);
    for (float& x : b.next_obs) x = n(rng);
    for (uint32_t j = 0; j < count; ++j) {
      const int64_t k = i + j;
      b.actions[j] = static_cast<int32_t>(k % worker::kNumActions);
      b.rewards[j] = n(rng);
      b.terminal[j] = k % 50 == 0;
      b.steps[j] = static_cast<uint8_t>(1 + k % config.replay.n_step);
    }
    replay->Add(b);
  }
  return *replay;
}

// args: 0 = network.preset wingman (the default), 1 = thesis (fig. 6.3, 84-32)
void BM_LearnerDefaultUpdate(benchmark::State& state) {
  DqnTrainConfig config;
  config.network.preset = state.range(0) ? "thesis" : "wingman";
  ReplayBuffer& replay = FullDefaultReplay();
  const auto spec = nn::NetworkSpec::From(config.network, replay.obs_dim(), worker::kNumActions);
  const uint64_t seed = 1;  // the config's master seed; the learner derives seed + 1 and seed + 3
  auto learner = MakeQLearner(config.train.algo, config.dqn, spec,
                              nn::ParseInit(config.network.init), seed + 1);
  std::mt19937_64 rng(seed + 3);
  Batch batch;
  MetricsWindow window;
  for (auto _ : state) {
    replay.Sample(config.dqn.batch_size, config.replay.beta0, rng, &batch);
    const UpdateMetrics m = learner->Update(batch);
    window.Add(m);
    if (m.accepted && replay.prioritized())
      replay.UpdatePriorities(batch.indices, learner->td_abs());
    benchmark::DoNotOptimize(m);
  }
  state.SetLabel(config.network.preset + " " + spec.ToString());
  state.counters["updates_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["params"] = static_cast<double>(learner->online().parameter_count());
  state.counters["replay_size"] = static_cast<double>(replay.size());
}
BENCHMARK(BM_LearnerDefaultUpdate)->Arg(0)->Arg(1)->MinTime(1.0);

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
