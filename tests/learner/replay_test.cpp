// Replay: ring-buffer overwrite, uniform and proportional sampling (chi-square goodness of fit),
// importance weights, n-step returns with termination and truncation, rejection of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <tuple>

#include "learner/replay.h"

namespace wingman::learner {
namespace {

// Critical value of the chi-square distribution with k degrees of freedom at p = 0.001
// (Wilson-Hilferty approximation, accurate to a fraction of a percent for k >= 10).
double ChiSquareCritical001(int k) {
  const double z = 3.090232;  // standard normal quantile at 0.999
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

double ChiSquare(const std::vector<int64_t>& observed, const std::vector<double>& expected) {
  double chi2 = 0;
  for (size_t i = 0; i < observed.size(); ++i) {
    const double d = double(observed[i]) - expected[i];
    chi2 += d * d / expected[i];
  }
  return chi2;
}

void AddIndexed(ReplayBuffer& replay, int i) {
  const std::vector<float> obs = {float(i), 0.0f}, next = {float(i) + 0.5f, 1.0f};
  ASSERT_TRUE(replay.Add(obs, i % 3, float(i), next, false));
}

TEST(Replay, RingBufferOverwritesTheOldest) {
  ReplayOptions o;
  o.capacity = 4;
  ReplayBuffer replay(2, o);
  for (int i = 0; i < 6; ++i) AddIndexed(replay, i);
  EXPECT_EQ(replay.size(), 4);
  EXPECT_EQ(replay.added(), 6);
  std::mt19937_64 rng(1);
  Batch b;
  std::set<int> seen;
  for (int k = 0; k < 50; ++k) {
    replay.Sample(4, 0.4, rng, &b);
    for (int j = 0; j < 4; ++j) {
      seen.insert(int(b.states(0, j)));
      EXPECT_FLOAT_EQ(b.states(0, 4 + j), b.states(0, j) + 0.5f);  // s' matches s
      EXPECT_FLOAT_EQ(b.rewards[j], b.states(0, j));
      EXPECT_EQ(b.actions[j], int(b.states(0, j)) % 3);
    }
  }
  EXPECT_EQ(seen, (std::set<int>{2, 3, 4, 5}));  // 0 and 1 were overwritten
  EXPECT_EQ(replay.memory_bytes(), 4 * (2 * 2 * 4 + 4 + 4 + 2));
}

TEST(Replay, UniformSamplingPassesChiSquare) {
  const int n = 50;
  ReplayOptions o;
  o.capacity = n;
  ReplayBuffer replay(2, o);
  for (int i = 0; i < n; ++i) AddIndexed(replay, i);
  std::mt19937_64 rng(2);
  Batch b;
  std::vector<int64_t> counts(n, 0);
  const int draws = 2000;
  for (int k = 0; k < draws; ++k) {
    replay.Sample(32, 0.4, rng, &b);
    for (int j = 0; j < 32; ++j) ++counts[b.indices[j]];
    EXPECT_FLOAT_EQ(b.weights.minCoeff(), 1.0f);
  }
  const std::vector<double> expected(n, draws * 32.0 / n);
  EXPECT_LT(ChiSquare(counts, expected), ChiSquareCritical001(n - 1));
  // The test can fail: a sampler that never draws the last slot is rejected.
  std::vector<int64_t> biased = counts;
  biased[0] += biased[n - 1];
  biased[n - 1] = 0;
  EXPECT_GT(ChiSquare(biased, expected), ChiSquareCritical001(n - 1));
}

TEST(Replay, PrioritizedSamplingIsProportional) {
  const int n = 40;
  ReplayOptions o;
  o.capacity = 64;
  o.prioritized = true;
  o.alpha = 1.0;
  o.eps = 0.0;
  ReplayBuffer replay(2, o);
  for (int i = 0; i < n; ++i) AddIndexed(replay, i);
  // Priorities p_i = i + 1 (|delta| = i + 1, alpha = 1).
  std::vector<int64_t> idx(n);
  std::vector<float> td(n);
  std::iota(idx.begin(), idx.end(), 0);
  for (int i = 0; i < n; ++i) td[i] = float(i + 1);
  replay.UpdatePriorities(idx, td);
  const double total = n * (n + 1) / 2.0;
  std::mt19937_64 rng(3);
  Batch b;
  std::vector<int64_t> counts(n, 0);
  const int draws = 3000, B = 32;
  const double beta = 0.5;
  for (int k = 0; k < draws; ++k) {
    replay.Sample(B, beta, rng, &b);
    for (int j = 0; j < B; ++j) {
      const int64_t i = b.indices[j];
      ++counts[i];
      // w_i = (N P(i))^-beta / max_k w_k, and max_k w_k belongs to the smallest priority (1).
      const double w = std::pow(n * (i + 1) / total, -beta) / std::pow(n * 1.0 / total, -beta);
      ASSERT_NEAR(b.weights[j], w, 1e-5);
    }
  }
  std::vector<double> expected(n);
  for (int i = 0; i < n; ++i) expected[i] = draws * B * (i + 1) / total;
  EXPECT_LT(ChiSquare(counts, expected), ChiSquareCritical001(n - 1));
  // Uniform counts would not pass as proportional.
  const std::vector<int64_t> uniform(n, draws * B / n);
  EXPECT_GT(ChiSquare(uniform, expected), ChiSquareCritical001(n - 1));
}

TEST(Replay, SumTreeFindsPrefixes) {
  SumTree tree(5);
  const double p[5] = {1, 0, 2, 3, 4};
  for (int i = 0; i < 5; ++i) tree.Set(i, p[i]);
  EXPECT_DOUBLE_EQ(tree.Total(), 10.0);
  EXPECT_DOUBLE_EQ(tree.Min(), 0.0);
  EXPECT_EQ(tree.Find(0.0), 0);
  EXPECT_EQ(tree.Find(0.999), 0);
  EXPECT_EQ(tree.Find(1.0), 2);  // slot 1 has zero mass
  EXPECT_EQ(tree.Find(2.999), 2);
  EXPECT_EQ(tree.Find(3.0), 3);
  EXPECT_EQ(tree.Find(9.999), 4);
}

TEST(Replay, RejectsNonFiniteAndMalformedInput) {
  ReplayBuffer replay(2, ReplayOptions{});
  const std::vector<float> ok = {0, 0}, bad = {NAN, 0};
  EXPECT_FALSE(replay.Add(bad, 0, 1.0f, ok, false));
  EXPECT_FALSE(replay.Add(ok, 0, INFINITY, ok, false));
  EXPECT_EQ(replay.rejected(), 2);
  EXPECT_EQ(replay.size(), 0);
  EXPECT_THROW(replay.Add(std::vector<float>{0, 0, 0}, 0, 1.0f, ok, false), std::invalid_argument);
  TransitionBatch tb;
  tb.obs_dim = 3;
  tb.count = 1;
  EXPECT_THROW(replay.Add(tb), std::invalid_argument);
  ReplayOptions zero;
  zero.capacity = 0;
  EXPECT_THROW(ReplayBuffer(2, zero), std::invalid_argument);
}

TEST(Replay, TransitionBatchTruncationBootstraps) {
  ReplayBuffer replay(1, ReplayOptions{});
  TransitionBatch tb;
  tb.obs_dim = 1;
  tb.count = 2;
  tb.obs = {1, 2};
  tb.next_obs = {2, 3};
  tb.actions = {0, 1};
  tb.rewards = {0.5f, 1.5f};
  tb.terminal = {0, 0};
  tb.truncated = {0, 1};  // the second one hit the step limit: still bootstraps
  EXPECT_EQ(replay.Add(tb), 2);
  std::mt19937_64 rng(4);
  Batch b;
  replay.Sample(16, 0.4, rng, &b);
  for (int j = 0; j < 16; ++j) EXPECT_EQ(b.terminal[j], 0.0f);
}

TEST(NStep, ReturnsTerminationAndTruncation) {
  const double gamma = 0.9;
  ReplayOptions o;
  o.capacity = 100;
  ReplayBuffer replay(1, o);
  NStepAccumulator acc(2, 3, gamma, 1);
  // Stream 0: 5 steps, terminal at the last; rewards 1..5, states 0..5.
  for (int t = 0; t < 5; ++t) {
    acc.Push(0, std::vector<float>{float(t)}, t % 5, float(t + 1), std::vector<float>{float(t + 1)},
             t == 4, false, &replay);
  }
  // Emitted: t=0..2 with 3 steps (s' = t+3), then t=3 (2 steps, terminal), t=4 (1 step, terminal).
  EXPECT_EQ(replay.size(), 5);
  std::mt19937_64 rng(5);
  Batch b;
  std::map<int, std::tuple<float, float, float, int>> by_state;  // s -> (R, s', terminal, n)
  for (int k = 0; k < 40; ++k) {
    replay.Sample(8, 0.4, rng, &b);
    for (int j = 0; j < 8; ++j) {
      by_state[int(b.states(0, j))] = {b.rewards[j], b.states(0, 8 + j), b.terminal[j], b.nsteps[j]};
    }
  }
  ASSERT_EQ(by_state.size(), 5u);
  auto R = [&](int t, int m) {
    double r = 0, d = 1;
    for (int k = 0; k < m; ++k, d *= gamma) r += d * (t + k + 1);
    return float(r);
  };
  for (int t = 0; t < 3; ++t) {
    EXPECT_FLOAT_EQ(std::get<0>(by_state[t]), R(t, 3)) << t;
    EXPECT_FLOAT_EQ(std::get<1>(by_state[t]), float(t + 3));
    EXPECT_EQ(std::get<2>(by_state[t]), t == 2 ? 1.0f : 0.0f);  // t=2's window ends at the terminal
    EXPECT_EQ(std::get<3>(by_state[t]), 3);
  }
  EXPECT_FLOAT_EQ(std::get<0>(by_state[3]), R(3, 2));
  EXPECT_EQ(std::get<2>(by_state[3]), 1.0f);
  EXPECT_EQ(std::get<3>(by_state[3]), 2);
  EXPECT_FLOAT_EQ(std::get<0>(by_state[4]), R(4, 1));
  EXPECT_EQ(std::get<3>(by_state[4]), 1);

  // Stream 1: truncated after 2 steps: both flushed, non-terminal, bootstrapping from s_2.
  ReplayBuffer replay2(1, o);
  acc.Push(1, std::vector<float>{10}, 0, 1.0f, std::vector<float>{11}, false, false, &replay2);
  EXPECT_EQ(replay2.size(), 0);
  acc.Push(1, std::vector<float>{11}, 0, 2.0f, std::vector<float>{12}, false, true, &replay2);
  EXPECT_EQ(replay2.size(), 2);
  replay2.Sample(8, 0.4, rng, &b);
  for (int j = 0; j < 8; ++j) {
    EXPECT_EQ(b.terminal[j], 0.0f);
    EXPECT_FLOAT_EQ(b.states(0, 8 + j), 12.0f);
    if (b.states(0, j) == 10.0f) {
      EXPECT_FLOAT_EQ(b.rewards[j], 1.0f + 0.9f * 2.0f);
      EXPECT_EQ(b.nsteps[j], 2);
    } else {
      EXPECT_FLOAT_EQ(b.rewards[j], 2.0f);
      EXPECT_EQ(b.nsteps[j], 1);
    }
  }
}

// A DDS worker runs the accumulator into its outgoing TransitionBatch (steps = m per transition);
// the learner's replay then holds exactly what the in-process trainer's replay holds.
TEST(NStep, WorkerBatchesCarryTheStepsTheReplayStores) {
  const double gamma = 0.9;
  ReplayOptions o;
  o.capacity = 100;
  NStepAccumulator direct_acc(1, 3, gamma, 1), worker_acc(1, 3, gamma, 1);
  ReplayBuffer direct(1, o), learner(1, o);
  TransitionBatch batch;
  batch.obs_dim = 1;
  auto sink = [&](std::span<const float> s, int32_t a, float ret, std::span<const float> s2,
                  bool term, int m) {
    batch.obs.push_back(s[0]);
    batch.next_obs.push_back(s2[0]);
    batch.actions.push_back(a);
    batch.rewards.push_back(ret);
    batch.terminal.push_back(term);
    batch.truncated.push_back(0);
    batch.steps.push_back(static_cast<uint8_t>(m));
    ++batch.count;
  };
  for (int t = 0; t < 4; ++t) {  // terminal at t = 3: 4 transitions with m = 3, 3, 2, 1
    const std::vector<float> s{float(t)}, s2{float(t + 1)};
    direct_acc.Push(0, s, 1, float(t + 1), s2, t == 3, false, &direct);
    worker_acc.Push(0, s, 1, float(t + 1), s2, t == 3, false, sink);
  }
  ASSERT_EQ(batch.count, 4u);
  EXPECT_EQ(batch.steps, (std::vector<uint8_t>{3, 3, 2, 1}));
  EXPECT_EQ(learner.Add(batch), 4);
  std::mt19937_64 r1(3), r2(3);
  Batch a, b;
  direct.Sample(16, 0.4, r1, &a);
  learner.Sample(16, 0.4, r2, &b);
  for (int j = 0; j < 16; ++j) {
    EXPECT_EQ(a.states(0, j), b.states(0, j));
    EXPECT_EQ(a.rewards[j], b.rewards[j]);
    EXPECT_EQ(a.nsteps[j], b.nsteps[j]);
    EXPECT_EQ(a.terminal[j], b.terminal[j]);
  }
  batch.steps.pop_back();  // steps of the wrong length: a shape error
  EXPECT_THROW(learner.Add(batch), std::invalid_argument);
}

}  // namespace
}  // namespace wingman::learner
