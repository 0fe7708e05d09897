// Network checkpoints: a versioned little-endian binary file (docs/checkpoint-format.md).
//
//   offset  size  field
//   0       8     magic "WNGMNET\0"
//   8       4     u32 format version (1)
//   12      4     u32 architecture string length L
//   16      L     architecture (NetworkSpec::ToString, e.g. "mlp-v1 in=3 hidden=84,32 ...")
//   16+L    4     u32 metadata length M (a JSON object: algorithm, updates, env steps, ...)
//   20+L    M     metadata
//   20+L+M  8     u64 parameter count P
//   28+L+M  4P    float32 parameters (QNetwork::parameters(), layer by layer, W col-major then b)
//   ...     4     u32 CRC-32 (IEEE) of every byte before it
//
// Loading checks every length against the file size, the CRC, the parameter count against the
// architecture, and (when the caller expects one) the architecture itself; each failure throws
// CheckpointError naming the file and what is wrong.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "learner/nn/actor_critic.h"
#include "learner/nn/network.h"

namespace wingman::learner::nn {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr uint32_t kCheckpointVersion = 1;

struct Checkpoint {
  std::string architecture;   // NetworkSpec::ToString()
  std::string metadata;       // JSON text
  std::vector<float> params;  // [P]
};

uint32_t Crc32(const void* data, size_t size, uint32_t crc = 0);

// Serialises / writes (atomically: temporary file + rename) a network with its metadata.
std::string EncodeCheckpoint(const QNetwork& net, const std::string& metadata);
void SaveCheckpoint(const std::filesystem::path& path, const QNetwork& net,
                    const std::string& metadata);

// Parses a file; throws CheckpointError on a bad magic, version, length, CRC or parameter count.
Checkpoint DecodeCheckpoint(const std::string& bytes, const std::string& source);
Checkpoint ReadCheckpoint(const std::filesystem::path& path);

// Loads into an existing network; throws CheckpointError if the file is of another architecture.
void LoadCheckpoint(const std::filesystem::path& path, QNetwork* net);

// The actor-critic of A3C / PPO in the same format; its architecture is ActorCriticSpec::ToString
// ("ac-v1 ..."), and decoding checks the parameter count against whichever kind the file names.
std::string EncodeCheckpoint(const ActorCritic& net, const std::string& metadata);
void SaveCheckpoint(const std::filesystem::path& path, const ActorCritic& net,
                    const std::string& metadata);
void LoadCheckpoint(const std::filesystem::path& path, ActorCritic* net);

}  // namespace wingman::learner::nn
