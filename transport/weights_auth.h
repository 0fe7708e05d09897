// Which weights a worker may load: those of its run's learner, with finite parameters.
// The launcher draws a key for the run (32 random bytes) and hands it to the learner and to every
// worker in the environment (WINGMAN_RUN_KEY, 64 hex digits; across hosts the 0600 environment
// file of deploy/multihost). The learner signs every weights sample with
//   mac = HMAC-SHA256(key, len(run_id) | run_id | version | len(architecture) | architecture |
//                     params)                              (integers as 8 little-endian bytes)
// and a worker that holds the key loads only samples whose mac verifies, so that a participant
// without the key can neither poison the weights nor announce a version from the future (every
// version the worker follows is one the learner signed). Without a key the DDS edge pins the
// first learner participant it hears from instead (worker_dds.cpp). The check is plain code,
// without DDS, so that it is tested on its own.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "common/messages.h"

namespace wingman::transport {

inline constexpr const char* kRunKeyVariable = "WINGMAN_RUN_KEY";
using RunKey = std::array<uint8_t, 32>;
using WeightsMac = std::array<uint8_t, 32>;

// A new random key and its text form (64 hex digits).
RunKey NewRunKey();
std::string RunKeyHex(const RunKey& key);
// $WINGMAN_RUN_KEY, if set; throws std::invalid_argument (with what is wrong, not the value) if
// it is not 64 hex digits.
std::optional<RunKey> RunKeyFromEnvironment();

WeightsMac SignWeights(const RunKey& key, const WeightsMessage& weights);

enum class WeightsVerdict { kAccepted, kNonFinite, kUnsigned, kBadSignature };
const char* ToString(WeightsVerdict verdict);  // accepted | non_finite | unsigned | bad_signature

// Finite parameters and, with a key, a mac that verifies (compared in constant time).
WeightsVerdict CheckWeights(const std::optional<RunKey>& key, const WeightsMessage& weights);

}  // namespace wingman::transport
