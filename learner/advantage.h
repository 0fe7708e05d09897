// Advantage and return estimators over a segment of T steps of E environments, arrays [T, E]
// row-major (index t * E + e, the RolloutSegment layout).
//
// Episode ends inside a segment: terminal[t, e] means s_{t+1} is terminal (no bootstrap);
// truncated[t, e] means the episode was cut by the step limit after step t: the continuation is
// V of the cut episode's last observation, given in truncation_values[t, e] (nullptr: 0, i.e. a
// cut is treated as terminal). Either way nothing is carried from step t + 1 (a new episode).
// bootstrap[e] = V(s_T) of the observation after the segment.
//
//   n-step returns (A3C, Mnih et al. 2016, algorithm S3):
//     R_t = r_t + gamma * R_{t+1},  R_T = V(s_T)                 advantage A_t = R_t - V(s_t)
//   GAE(lambda) (Schulman et al. 2016, eq. 16):
//     delta_t = r_t + gamma V(s_{t+1}) - V(s_t),  A_t = delta_t + gamma lambda A_{t+1},  R_t = A_t
//     + V(s_t)
//   V-trace (Espeholt et al. 2018, eq. 1 and remark 1), with the importance ratios
//   pi(a_t|s_t) / mu(a_t|s_t) = exp(log_rho_t), rho_t = min(rho_bar, .), c_t = lambda min(c_bar,
//   .):
//     v_t = V(s_t) + rho_t delta_t + gamma c_t (v_{t+1} - V(s_{t+1})),   v_T = V(s_T)
//     policy-gradient advantage  A_t = rho_t (r_t + gamma v_{t+1} - V(s_t))
#pragma once

#include <cstdint>
#include <span>

namespace wingman::learner {

struct SegmentView {
  int steps = 0;                             // T
  int envs = 0;                              // E
  std::span<const float> rewards;            // [T, E]
  std::span<const float> values;             // [T, E] V(s_t)
  std::span<const float> bootstrap;          // [E] V(s_T)
  std::span<const uint8_t> terminal;         // [T, E]
  std::span<const uint8_t> truncated;        // [T, E]
  std::span<const float> truncation_values;  // [T, E] or empty (cut = terminal)
};

// Throws std::invalid_argument naming the array whose size does not match T and E.
void CheckSegmentView(const SegmentView& s);

// Writes returns [T, E] and advantages [T, E].
void NStepReturns(const SegmentView& s, float gamma, std::span<float> returns,
                  std::span<float> advantages);
void Gae(const SegmentView& s, float gamma, float lambda, std::span<float> returns,
         std::span<float> advantages);

struct VTraceOptions {
  float rho_bar = 1.0f;  // clip of the importance weight in delta (rho bar)
  float c_bar = 1.0f;    // clip of the trace-cutting coefficient (c bar)
  float lambda = 1.0f;   // remark 1 of the paper: c_t = lambda min(c_bar, ratio)
};
// log_rho: [T, E] log pi(a_t|s_t) - log mu(a_t|s_t). Writes the targets v_t [T, E] (the value
// loss regresses V(s_t) on them) and the policy-gradient advantages [T, E].
void VTrace(const SegmentView& s, std::span<const float> log_rho, float gamma,
            const VTraceOptions& options, std::span<float> vs, std::span<float> advantages);

// 1 - Var(returns - values) / Var(returns) (1: perfect value function; <= 0: no better than a
// constant); 0 when Var(returns) = 0.
float ExplainedVariance(std::span<const float> values, std::span<const float> returns);

}  // namespace wingman::learner
