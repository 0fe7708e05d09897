// Learning tests as a vote over seeds: a training run passes or fails its threshold by the luck
// of its seed, so a test asks k of n seeds. Seeds run in order and the vote stops as soon as it
// is decided (k passed, or k can no longer pass): k runs when the seeds pass, n at most.
#pragma once

#include <cstdio>
#include <functional>
#include <string>

namespace wingman::learning_tests {

struct SeedVote {
  int k = 0, n = 0;
  int ran = 0, passed = 0;
  std::string figures;  // "seed 1: ... pass; seed 2: ..."
  bool ok() const { return passed >= k; }
};

// Runs `trial(seed, &figure)` for seeds first_seed, first_seed + 1, ... until the vote is decided;
// trial returns whether its seed passed and describes what it measured in *figure.
inline SeedVote KOfNSeeds(int k, int n, const std::function<bool(int seed, std::string* figure)>& trial,
                          int first_seed = 1) {
  SeedVote v;
  v.k = k;
  v.n = n;
  while (v.passed < k && v.passed + (n - v.ran) >= k) {
    const int seed = first_seed + v.ran;
    std::string figure;
    const bool pass = trial(seed, &figure);
    ++v.ran;
    v.passed += pass;
    if (!v.figures.empty()) v.figures += "; ";
    v.figures += "seed " + std::to_string(seed) + ": " + figure + (pass ? " pass" : " FAIL");
    std::printf("seed %d: %s %s (%d of %d passed, %d of %d needed)\n", seed, figure.c_str(),
                pass ? "pass" : "FAIL", v.passed, v.ran, k, n);
  }
  return v;
}

inline std::string Describe(const SeedVote& v) {
  return std::to_string(v.passed) + " of " + std::to_string(v.ran) + " seeds run passed, " +
         std::to_string(v.k) + " of " + std::to_string(v.n) + " needed: " + v.figures;
}

}  // namespace wingman::learning_tests
