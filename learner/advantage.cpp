#include "learner/advantage.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace wingman::learner {
namespace {

void CheckSize(const char* what, size_t got, size_t want) {
  if (got != want) {
    throw std::invalid_argument(std::string("segment: ") + what + " has " + std::to_string(got) +
                                " values, expected " + std::to_string(want));
  }
}

// V of the state after step t of env e when the episode goes on, or its replacement at an end.
// Returns the continuation value and whether step t + 1 belongs to the same episode.
struct Next {
  float value;
  bool carry;
};
Next NextValue(const SegmentView& s, int t, int e, const float* next_values) {
  const size_t i = static_cast<size_t>(t) * s.envs + e;
  if (s.terminal[i]) return {0.0f, false};
  if (s.truncated[i]) return {s.truncation_values.empty() ? 0.0f : s.truncation_values[i], false};
  return {next_values[e], true};
}

}  // namespace

void CheckSegmentView(const SegmentView& s) {
  if (s.steps < 1 || s.envs < 1) {
    throw std::invalid_argument("segment: needs T >= 1 and E >= 1, got T = " +
                                std::to_string(s.steps) + ", E = " + std::to_string(s.envs));
  }
  const size_t n = static_cast<size_t>(s.steps) * s.envs;
  CheckSize("rewards", s.rewards.size(), n);
  CheckSize("values", s.values.size(), n);
  CheckSize("bootstrap", s.bootstrap.size(), static_cast<size_t>(s.envs));
  CheckSize("terminal", s.terminal.size(), n);
  CheckSize("truncated", s.truncated.size(), n);
  if (!s.truncation_values.empty()) CheckSize("truncation_values", s.truncation_values.size(), n);
}

void NStepReturns(const SegmentView& s, float gamma, std::span<float> returns,
                  std::span<float> advantages) {
  CheckSegmentView(s);
  const int E = s.envs;
  std::vector<float> next(s.bootstrap.begin(), s.bootstrap.end());  // R_{t+1} per env   [E]
  for (int t = s.steps - 1; t >= 0; --t) {
    for (int e = 0; e < E; ++e) {
      const size_t i = static_cast<size_t>(t) * E + e;
      const Next n = NextValue(s, t, e, next.data());
      returns[i] = s.rewards[i] + gamma * n.value;
      advantages[i] = returns[i] - s.values[i];
    }
    std::copy_n(returns.begin() + static_cast<size_t>(t) * E, E, next.begin());
  }
}

void Gae(const SegmentView& s, float gamma, float lambda, std::span<float> returns,
         std::span<float> advantages) {
  CheckSegmentView(s);
  const int E = s.envs;
  std::vector<float> next_value(s.bootstrap.begin(), s.bootstrap.end());  // V(s_{t+1})   [E]
  std::vector<float> next_adv(E, 0.0f);                                   // A_{t+1}      [E]
  for (int t = s.steps - 1; t >= 0; --t) {
    for (int e = 0; e < E; ++e) {
      const size_t i = static_cast<size_t>(t) * E + e;
      const Next n = NextValue(s, t, e, next_value.data());
      const float delta = s.rewards[i] + gamma * n.value - s.values[i];
      advantages[i] = delta + (n.carry ? gamma * lambda * next_adv[e] : 0.0f);
      returns[i] = advantages[i] + s.values[i];
      next_adv[e] = advantages[i];
      next_value[e] = s.values[i];
    }
  }
}

void VTrace(const SegmentView& s, std::span<const float> log_rho, float gamma,
            const VTraceOptions& o, std::span<float> vs, std::span<float> advantages) {
  CheckSegmentView(s);
  const int E = s.envs;
  CheckSize("log_rho", log_rho.size(), static_cast<size_t>(s.steps) * E);
  std::vector<float> next_value(s.bootstrap.begin(), s.bootstrap.end());  // V(s_{t+1})  [E]
  std::vector<float> next_vs(s.bootstrap.begin(), s.bootstrap.end());     // v_{t+1}     [E]
  for (int t = s.steps - 1; t >= 0; --t) {
    for (int e = 0; e < E; ++e) {
      const size_t i = static_cast<size_t>(t) * E + e;
      const float ratio = std::exp(log_rho[i]);
      const float rho = std::min(o.rho_bar, ratio), c = o.lambda * std::min(o.c_bar, ratio);
      const Next n = NextValue(s, t, e, next_value.data());
      // At an episode end v_{t+1} is the end's own value (0 or V of the cut state): no trace.
      const float v_next = n.carry ? next_vs[e] : n.value;
      const float delta = rho * (s.rewards[i] + gamma * n.value - s.values[i]);
      vs[i] = s.values[i] + delta + (n.carry ? gamma * c * (next_vs[e] - next_value[e]) : 0.0f);
      advantages[i] = rho * (s.rewards[i] + gamma * v_next - s.values[i]);
      next_vs[e] = vs[i];
      next_value[e] = s.values[i];
    }
  }
}

float ExplainedVariance(std::span<const float> values, std::span<const float> returns) {
  const size_t n = returns.size();
  if (n == 0 || values.size() != n) return 0.0f;
  double mean_r = 0, mean_d = 0;
  for (size_t i = 0; i < n; ++i) {
    mean_r += returns[i];
    mean_d += returns[i] - values[i];
  }
  mean_r /= n;
  mean_d /= n;
  double var_r = 0, var_d = 0;
  for (size_t i = 0; i < n; ++i) {
    var_r += (returns[i] - mean_r) * (returns[i] - mean_r);
    const double d = returns[i] - values[i] - mean_d;
    var_d += d * d;
  }
  return var_r > 0 ? static_cast<float>(1.0 - var_d / var_r) : 0.0f;
}

}  // namespace wingman::learner
