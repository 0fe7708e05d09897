// The actor-critic network and its losses: finite-difference checks of the parameter gradient of
// the total loss (policy + value + entropy) for every architecture (shared / separate trunk,
// feed-forward / LSTM) and both objectives; the clipped objective against eq. 4.8 on a hand-made
// batch; the sign of the entropy gradient.
#include "learner/nn/actor_critic.h"
#include "learner/nn/checkpoint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <tuple>
#include <vector>

#include "learner/policy_loss.h"

namespace wingman::learner {
namespace {

using nn::ActorCritic;
using nn::ActorCriticSpec;
using nn::MatrixXf;
using nn::VectorXf;

struct Batch {
  int steps, envs;
  MatrixXf obs, state0;
  std::vector<uint8_t> reset;
  std::vector<int32_t> actions;
  std::vector<float> old_logp, advantages, returns;
};

Batch MakeBatch(const ActorCriticSpec& spec, int steps, int envs, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  Batch b{steps,
          envs,
          MatrixXf(spec.obs_dim, steps * envs),
          MatrixXf(spec.state_dim(), envs),
          std::vector<uint8_t>(steps * envs, 0),
          {},
          {},
          {},
          {}};
  for (Eigen::Index k = 0; k < b.obs.size(); ++k) b.obs.data()[k] = normal(rng);
  for (Eigen::Index k = 0; k < b.state0.size(); ++k) b.state0.data()[k] = 0.5f * normal(rng);
  if (steps > 2) b.reset[2 * envs] = 1;
  std::uniform_int_distribution<int> action(0, spec.num_actions - 1);
  for (int i = 0; i < steps * envs; ++i) {
    b.actions.push_back(action(rng));
    b.old_logp.push_back(-1.6f + 0.3f * normal(rng));
    b.advantages.push_back(normal(rng));
    b.returns.push_back(normal(rng));
  }
  return b;
}

double Loss(ActorCritic& net, PolicyLoss& loss, const Batch& b, MatrixXf* dlogits,
            VectorXf* dvalues) {
  net.Forward(b.obs, b.steps, b.reset.data(), b.state0);
  dlogits->resize(net.spec().num_actions, b.obs.cols());
  dvalues->resize(b.obs.cols());
  return loss
      .Compute(net.logits(), net.values(),
               PolicyLossBatch{b.actions, b.old_logp, b.advantages, b.returns}, *dlogits, *dvalues)
      .total;
}

class ActorCriticGradient
    : public ::testing::TestWithParam<std::tuple<bool, int, PolicyObjective>> {};

TEST_P(ActorCriticGradient, TotalLossMatchesFiniteDifferences) {
  const auto [shared, lstm, objective] = GetParam();
  ActorCriticSpec spec;
  spec.obs_dim = 3;
  spec.num_actions = 5;
  spec.hidden = {6};
  spec.activation = nn::Activation::kTanh;
  spec.shared = shared;
  spec.lstm = lstm;
  ActorCritic net(spec);
  net.Initialize(nn::Init::kXavier, 5);
  // Larger policy weights than the 0.01 head gain, so the policy term is not negligible.
  for (float& p : net.parameters()) p *= 3.0f;
  PolicyLossOptions options;
  options.objective = objective;
  options.entropy_coef = 0.1f;
  options.clip_eps = 0.2f;
  PolicyLoss loss(options);
  const Batch b = MakeBatch(spec, lstm > 0 ? 4 : 1, lstm > 0 ? 3 : 8, 9);
  MatrixXf dlogits;
  VectorXf dvalues;
  Loss(net, loss, b, &dlogits, &dvalues);
  net.Backward(dlogits, dvalues);
  const std::vector<float> analytic(net.gradients().begin(), net.gradients().end());
  const double h = 1e-3;
  double scale = 1e-3, worst = 0;
  std::vector<double> numeric(analytic.size());
  auto params = net.parameters();
  for (size_t k = 0; k < params.size(); ++k) {
    const float keep = params[k];
    params[k] = keep + static_cast<float>(h);
    const double fp = Loss(net, loss, b, &dlogits, &dvalues);
    params[k] = keep - static_cast<float>(h);
    const double fm = Loss(net, loss, b, &dlogits, &dvalues);
    params[k] = keep;
    numeric[k] = (fp - fm) / (2 * h);
    scale = std::max(scale, std::abs(numeric[k]));
  }
  for (size_t k = 0; k < analytic.size(); ++k) {
    worst = std::max(worst, std::abs(analytic[k] - numeric[k]) / scale);
  }
  EXPECT_LT(worst, 2e-2) << spec.ToString() << " gradient scale " << scale;
}

INSTANTIATE_TEST_SUITE_P(Architectures, ActorCriticGradient,
                         ::testing::Combine(::testing::Bool(), ::testing::Values(0, 4),
                                            ::testing::Values(PolicyObjective::kVanilla,
                                                              PolicyObjective::kClipped)));

// Logits 0: pi = 1/5 for every action, log pi = -log 5. old log-probabilities set the ratios.
TEST(PolicyLoss, ClippedObjectiveIsEq48ForBothSignsOfTheAdvantage) {
  const float logp = -std::log(5.0f);
  const std::vector<float> ratio = {1.5f, 1.5f, 0.5f, 0.5f, 1.0f, 1.1f};
  const std::vector<float> adv = {2.0f, -2.0f, 2.0f, -2.0f, 2.0f, -1.0f};
  // min(r A, clip(r, 0.8, 1.2) A), by hand:
  const std::vector<float> expected = {2.4f, -3.0f, 1.0f, -1.6f, 2.0f, -1.1f};
  // The gradient flows only where the unclipped term is the minimum (not samples 0 and 3).
  const std::vector<bool> has_gradient = {false, true, true, false, true, true};
  const int n = 6;
  std::vector<float> old_logp(n), returns(n, 0.0f);
  std::vector<int32_t> actions = {0, 1, 2, 3, 4, 0};
  for (int j = 0; j < n; ++j) old_logp[j] = logp - std::log(ratio[j]);
  PolicyLossOptions options;
  options.objective = PolicyObjective::kClipped;
  options.clip_eps = 0.2f;
  options.entropy_coef = 0.0f;
  options.value_coef = 0.0f;
  PolicyLoss loss(options);
  MatrixXf logits = MatrixXf::Zero(5, n), dlogits(5, n);
  VectorXf values = VectorXf::Zero(n), dvalues(n);
  const PolicyLossTerms t = loss.Compute(
      logits, values, PolicyLossBatch{actions, old_logp, adv, returns}, dlogits, dvalues);
  double objective = 0;
  for (float e : expected) objective += e;
  EXPECT_NEAR(t.policy_loss, -objective / n, 1e-5);
  EXPECT_NEAR(t.clip_fraction, 4.0f / 6.0f, 1e-6);  // |r - 1| > 0.2: samples 0, 1, 2, 3
  for (int j = 0; j < n; ++j) {
    if (has_gradient[j]) {
      // dL/dz_a = -(1/N) r A (1 - pi_a): descending it raises pi_a when A > 0.
      EXPECT_NEAR(dlogits(actions[j], j), -ratio[j] * adv[j] * (1.0f - 0.2f) / n, 1e-5) << j;
    } else {
      EXPECT_EQ(dlogits.col(j).norm(), 0.0f) << j;
    }
  }
}

TEST(PolicyLoss, VanillaObjectiveIsEq44) {
  // -(1/N) sum log pi(a|s) A, plus the value and entropy terms.
  MatrixXf logits(3, 2);
  logits << 1.0f, 0.0f, 2.0f, 0.0f, 0.5f, 0.0f;
  const std::vector<int32_t> actions = {1, 2};
  const std::vector<float> adv = {1.5f, -0.5f}, returns = {1.0f, 2.0f};
  VectorXf values(2);
  values << 0.5f, 3.0f;
  PolicyLossOptions options;  // vanilla, value 0.5, entropy 0.01
  PolicyLoss loss(options);
  MatrixXf dlogits(3, 2);
  VectorXf dvalues(2);
  const auto t =
      loss.Compute(logits, values, PolicyLossBatch{actions, {}, adv, returns}, dlogits, dvalues);
  const double lse0 = std::log(std::exp(1.0) + std::exp(2.0) + std::exp(0.5));
  const double lp0 = 2.0 - lse0, lp1 = 0.0 - std::log(3.0);
  EXPECT_NEAR(t.policy_loss, -(lp0 * 1.5 + lp1 * -0.5) / 2, 1e-5);
  EXPECT_NEAR(t.value_loss, (0.5 * 0.25 + 0.5 * 1.0) / 2, 1e-6);
  EXPECT_NEAR(
      t.entropy,
      (0.0 + std::log(3.0)) / 2 + -(std::exp(1.0 - lse0) * (1.0 - lse0) + std::exp(lp0) * lp0 +
                                    std::exp(0.5 - lse0) * (0.5 - lse0)) /
                                      2,
      1e-5);
  EXPECT_NEAR(dvalues[0], 0.5 * (0.5 - 1.0) / 2, 1e-6);
}

TEST(PolicyLoss, EntropyGradientRaisesEntropyAndVanishesAtUniform) {
  PolicyLossOptions options;
  options.entropy_coef = 1.0f;
  options.value_coef = 0.0f;
  PolicyLoss loss(options);
  MatrixXf logits(5, 1);
  logits << 2.0f, -1.0f, 0.5f, 0.0f, 1.0f;
  const std::vector<int32_t> actions = {0};
  const std::vector<float> zero = {0.0f};
  VectorXf values = VectorXf::Zero(1), dvalues(1);
  MatrixXf dlogits(5, 1);
  const auto before =
      loss.Compute(logits, values, PolicyLossBatch{actions, {}, zero, zero}, dlogits, dvalues);
  // Gradient descent on L = -H moves towards higher entropy: the largest logit goes down,
  // the smallest up.
  EXPECT_GT(dlogits(0, 0), 0.0f);
  EXPECT_LT(dlogits(1, 0), 0.0f);
  const MatrixXf stepped = logits - 0.1f * dlogits;
  const auto after =
      loss.Compute(stepped, values, PolicyLossBatch{actions, {}, zero, zero}, dlogits, dvalues);
  EXPECT_GT(after.entropy, before.entropy);
  loss.Compute(MatrixXf::Constant(5, 1, 0.3f), values, PolicyLossBatch{actions, {}, zero, zero},
               dlogits, dvalues);
  EXPECT_LT(dlogits.norm(), 1e-7f);
}

TEST(PolicyLoss, RejectsAnActionOutsideTheHead) {
  PolicyLoss loss(PolicyLossOptions{});
  MatrixXf logits = MatrixXf::Zero(5, 1), dlogits(5, 1);
  VectorXf values = VectorXf::Zero(1), dvalues(1);
  const std::vector<int32_t> actions = {5};
  const std::vector<float> zero = {0.0f};
  EXPECT_THROW(
      loss.Compute(logits, values, PolicyLossBatch{actions, {}, zero, zero}, dlogits, dvalues),
      std::invalid_argument);
}

TEST(ActorCriticSpec, StringRoundTripsAndCountsParameters) {
  nn::ActorCriticOptions o;
  o.memory = "lstm";
  o.lstm_size = 8;
  o.trunk = "separate";
  const ActorCriticSpec spec = ActorCriticSpec::From(o, 3, 5);
  EXPECT_EQ(ActorCriticSpec::Parse(spec.ToString()), spec);
  // two towers: 3->64->64, LSTM(64 -> 8), heads 8->5 and 8->1
  const int64_t tower = (64 * 3 + 64) + (64 * 64 + 64) + 4 * 8 * 64 + 4 * 8 * 8 + 4 * 8;
  EXPECT_EQ(spec.ParameterCount(), 2 * tower + (8 * 5 + 5) + (8 + 1));
  EXPECT_EQ(spec.state_dim(), 2 * 2 * 8);
  EXPECT_THROW(ActorCriticSpec::Parse("mlp-v1 in=3"), std::invalid_argument);
  o.memory = "gru";
  EXPECT_THROW(ActorCriticSpec::From(o, 3, 5), std::invalid_argument);
}

TEST(SampleCategorical, InverseCdf) {
  VectorXf logits(3);
  logits << 0.0f, std::log(3.0f), 0.0f;  // p = 0.2, 0.6, 0.2
  float logp = 0;
  EXPECT_EQ(nn::SampleCategorical(logits, 0.1f, &logp), 0);
  EXPECT_EQ(nn::SampleCategorical(logits, 0.5f, &logp), 1);
  EXPECT_NEAR(logp, std::log(0.6f), 1e-6);
  EXPECT_EQ(nn::SampleCategorical(logits, 0.95f, &logp), 2);
}

TEST(ActorCriticCheckpoint, RoundTripsBitExactlyAndRejectsOtherArchitectures) {
  nn::ActorCriticOptions o;
  o.memory = "lstm";
  o.lstm_size = 8;
  ActorCritic net(ActorCriticSpec::From(o, 3, 5));
  net.Initialize(nn::Init::kOrthogonal, 3);
  const auto path = std::filesystem::temp_directory_path() / "wingman_ac_checkpoint_test.wnet";
  nn::SaveCheckpoint(path, net, R"({"algo":"ppo"})");
  ActorCritic loaded(net.spec());
  nn::LoadCheckpoint(path, &loaded);
  ASSERT_EQ(loaded.parameter_count(), net.parameter_count());
  EXPECT_TRUE(std::equal(net.parameters().begin(), net.parameters().end(),
                         loaded.parameters().begin()));
  EXPECT_EQ(nn::ReadCheckpoint(path).metadata, R"({"algo":"ppo"})");
  o.memory = "none";
  ActorCritic other(ActorCriticSpec::From(o, 3, 5));
  EXPECT_THROW(nn::LoadCheckpoint(path, &other), nn::CheckpointError);
  nn::QNetwork q(nn::NetworkSpec{3, 5, {84, 32}, nn::Activation::kReLU, nn::Head::kQ});
  EXPECT_THROW(nn::LoadCheckpoint(path, &q), nn::CheckpointError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace wingman::learner
