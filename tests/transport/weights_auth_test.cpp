#include "transport/weights_auth.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

namespace wingman::transport {
namespace {

WeightsMessage Weights() {
  WeightsMessage w;
  w.run_id = "run";
  w.version = 7;
  w.architecture = "mlp-v1 in=3 hidden=4 act=relu head=q actions=2";
  w.params = {0.5f, -1.0f, 2.0f};
  return w;
}

TEST(WeightsAuth, OnlyTheKeyHolderSignsWeightsThatVerify) {
  const RunKey key = NewRunKey();
  WeightsMessage w = Weights();
  const WeightsMac mac = SignWeights(key, w);
  w.mac.assign(mac.begin(), mac.end());
  EXPECT_EQ(CheckWeights(key, w), WeightsVerdict::kAccepted);
  // Any change the signer did not make: the version (a version from the future), one
  // parameter, the run, the architecture; another key; no mac at all.
  for (auto change : std::vector<std::function<void(WeightsMessage&)>>{
           [](WeightsMessage& m) { m.version = 1000000; },
           [](WeightsMessage& m) { m.params[1] = 0.0f; },
           [](WeightsMessage& m) { m.run_id = "other"; },
           [](WeightsMessage& m) { m.architecture += " "; }}) {
    WeightsMessage forged = w;
    change(forged);
    EXPECT_EQ(CheckWeights(key, forged), WeightsVerdict::kBadSignature);
  }
  EXPECT_EQ(CheckWeights(NewRunKey(), w), WeightsVerdict::kBadSignature);
  WeightsMessage unsigned_weights = w;
  unsigned_weights.mac.clear();
  EXPECT_EQ(CheckWeights(key, unsigned_weights), WeightsVerdict::kUnsigned);
}

TEST(WeightsAuth, NonFiniteWeightsAreRefusedEvenWhenSigned) {
  const RunKey key = NewRunKey();
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    WeightsMessage w = Weights();
    w.params[2] = bad;
    const WeightsMac mac = SignWeights(key, w);
    w.mac.assign(mac.begin(), mac.end());
    EXPECT_EQ(CheckWeights(key, w), WeightsVerdict::kNonFinite);
    EXPECT_EQ(CheckWeights(std::nullopt, w), WeightsVerdict::kNonFinite);
  }
  EXPECT_EQ(CheckWeights(std::nullopt, Weights()), WeightsVerdict::kAccepted);
}

TEST(WeightsAuth, TheKeyComesFromTheEnvironmentAsHexAndBadTextIsAnError) {
  const RunKey key = NewRunKey();
  ::setenv(kRunKeyVariable, RunKeyHex(key).c_str(), 1);
  EXPECT_EQ(RunKeyFromEnvironment(), key);
  ::setenv(kRunKeyVariable, "abc", 1);
  EXPECT_THROW(RunKeyFromEnvironment(), std::invalid_argument);
  ::setenv(kRunKeyVariable, std::string(64, 'g').c_str(), 1);
  EXPECT_THROW(RunKeyFromEnvironment(), std::invalid_argument);
  ::unsetenv(kRunKeyVariable);
  EXPECT_FALSE(RunKeyFromEnvironment().has_value());
}

}  // namespace
}  // namespace wingman::transport
