// A3C: asynchronous advantage actor-critic (Mnih et al. 2016, algorithm S3; thesis eq. 4.4).
//
// Workers act T steps with the weights they last received and send the segment; the learner
// applies each segment as it arrives, with its current weights:
//   R_t = r_t + gamma R_{t+1},  R_T = V(s_T)              (n-step returns, advantage.h)
//   A_t = R_t - V(s_t)
//   L = -(1/N) sum log pi(a_t|s_t) A_t + c_v (1/N) sum 1/2 (R_t - V(s_t))^2 - beta H(pi(.|s_t))
// then one optimiser step (RMSProp in the paper). The lag of a segment is the learner's version
// minus the version the worker acted with; it is recorded for every segment. With
// correction = vtrace the off-policy gap of stale segments is corrected by V-trace (IMPALA,
// Espeholt et al. 2018): the value targets become v_t and the advantages rho_t (r_t + gamma
// v_{t+1} - V(s_t)), with truncated importance weights pi / mu. A2C (synchronous) is the case
// where every segment has lag 0, where V-trace reduces to the n-step returns (rho = c = 1).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/messages.h"
#include "learner/advantage.h"
#include "learner/nn/actor_critic.h"
#include "learner/nn/optimizer.h"
#include "learner/policy_loss.h"
#include "learner/rollout.h"

namespace wingman::learner {

struct A3cOptions {
  double gamma = 0.99;          // discount factor
  double reward_scale = 0.01;   // rewards are multiplied by this before the returns
  int rollout_steps = 32;       // t_max of Mnih et al. (5 there): steps per segment
  int actors = 4;               // in-process a3c: workers acting concurrently (train.envs split)
  // Measured on the learning-test set (A2C, 5M steps, seeds 1-3): Adam 5e-4 annealed, 32-step
  // segments and entropy 0.003 reach 0.920 / 0.900 / 0.855 held-out goal; the paper's RMSProp
  // 7e-4, t_max 5 and beta 0.01 stayed between 0.4 and 0.8.
  double learning_rate = 5e-4;  // optimiser step size (annealed to 0 with anneal_lr)
  std::string optimizer = "adam";     // rmsprop (paper) | adam
  double rms_alpha = 0.99;            // RMSProp decay
  double rms_eps = 1e-5;              // RMSProp epsilon
  bool anneal_lr = true;              // learning rate decays linearly to 0 over the budget
  double entropy_coef = 0.003;        // beta of eq. 4.4
  double value_coef = 0.5;            // weight of the value loss
  double max_grad_norm = 0.5;         // gradient L2-norm clip (0: off)
  std::string correction = "none";    // none: n-step returns | vtrace: V-trace for stale segments
  double rho_bar = 1.0;               // V-trace: clip of the importance weight rho
  double c_bar = 1.0;                 // V-trace: clip of the trace coefficient c
  int metrics_every = 100;            // updates per metrics line
  nn::ActorCriticOptions network;
  template <class V>
  void Visit(V& v) {
    v.Field("gamma", gamma, "discount factor", 0.0, 1.0);
    v.Field("reward_scale", reward_scale,
            "rewards are multiplied by this before the returns (value scale)", 1e-6, 1e6);
    v.Field("rollout_steps", rollout_steps, "steps per segment (t_max)", 1, 100000);
    v.Field("actors", actors,
            "algo a3c in one process: workers acting concurrently, train.envs split among them", 1,
            1024);
    v.Field("learning_rate", learning_rate, "optimiser step size", 1e-8, 1.0);
    v.Choice("optimizer", optimizer, "optimiser", {"rmsprop", "adam"});
    v.Field("rms_alpha", rms_alpha, "RMSProp decay of the mean square", 0.0, 1.0);
    v.Field("rms_eps", rms_eps, "RMSProp / Adam epsilon", 1e-12, 1.0);
    v.Field("anneal_lr", anneal_lr,
            "decay the learning rate linearly to 0 over the training budget (as the A3C paper)");
    v.Field("entropy_coef", entropy_coef, "entropy bonus beta (eq. 4.4)", 0.0, 10.0);
    v.Field("value_coef", value_coef, "value loss weight", 0.0, 100.0);
    v.Field("max_grad_norm", max_grad_norm, "gradient L2-norm clip (0: off)", 0.0, 1e9);
    v.Choice("correction", correction,
             "none: n-step returns; vtrace: V-trace correction of stale segments (IMPALA)",
             {"none", "vtrace"});
    v.Field("rho_bar", rho_bar, "V-trace: clip of the importance weight rho", 0.0, 1e6);
    v.Field("c_bar", c_bar, "V-trace: clip of the trace coefficient c", 0.0, 1e6);
    v.Field("metrics_every", metrics_every, "updates per learner metrics line", 1, 1000000);
    v.Section("network", network);
  }
};

struct A3cMetrics {
  bool accepted = false;  // false: the segment was rejected (see rejected_reason)
  std::string rejected_reason;
  uint64_t lag = 0;  // learner version - segment version
  PolicyLossTerms loss;
  float explained_variance = 0;
  float grad_norm = 0;
  float mean_rho = 1;  // mean pi / mu of the segment's actions (1 when on-policy)
};

class A3cLearner {
 public:
  A3cLearner(const A3cOptions& options, const nn::ActorCriticSpec& spec, uint64_t seed);
  // One gradient step on one segment, with the current weights (version() + 1 afterwards).
  // A malformed segment is rejected (counted) and changes nothing.
  A3cMetrics Update(const RolloutSegment& segment);
  // The share of the training budget done, in [0, 1]: with anneal_lr the next updates use
  // learning_rate * (1 - done) (kept above 1e-3 of it so the step size stays > 0).
  void SetProgress(double done);
  uint64_t version() const { return version_; }
  uint64_t rejected() const { return rejected_; }
  nn::ActorCritic& network() { return net_; }
  const nn::ActorCritic& network() const { return net_; }
  const A3cOptions& options() const { return options_; }
  // For training-state checkpoints (learner/learner_state.h).
  const nn::Optimizer& optimizer() const { return optimizer_; }
  nn::Optimizer& mutable_optimizer() { return optimizer_; }
  void SetCounters(uint64_t version, uint64_t rejected) { version_ = version, rejected_ = rejected; }

 private:
  A3cOptions options_;
  nn::ActorCritic net_;
  nn::Optimizer optimizer_;
  PolicyLoss loss_;
  SegmentInputs inputs_;
  std::vector<float> rewards_, returns_, advantages_, log_rho_;  // [T*E]
  nn::MatrixXf dlogits_;                                         // [A, (T+1)*E]
  nn::VectorXf dvalues_;                                         // [(T+1)*E]
  uint64_t version_ = 0, rejected_ = 0;
};

}  // namespace wingman::learner
