// libFuzzer harness for the training-state checkpoint reader (learner/learner_state.h): the whole
// path a resumed learner takes, StateFile::Decode, then RestoreQLearner, RestoreRng and
// RestoreReplay into a learner of the seeds' architecture (a tiny network: the seeds in
// tests/fuzz/corpus/checkpoint are real checkpoints of short `wingman launch` runs, written by
// tests/fuzz/make-checkpoint-seeds).
// The first byte is the mode: bit 0 set recomputes the CRC-32 over the mutated bytes, so that the
// fuzzer gets past the CRC into the section parsers (with it as stored, nearly every mutation ends
// at the CRC check, which is also worth fuzzing); bit 1 set restores into a prioritised replay
// buffer (the seeds hold one of each kind). A hostile checkpoint may only end in a
// CheckpointError naming the file; any other exception, a crash, an allocation beyond the
// fuzzer's RSS limit or a sanitizer report is a bug. Inputs that ever failed live in
// tests/fuzz/regressions/checkpoint/ and replay as a test.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "learner/learner_state.h"

namespace {

using namespace wingman::learner;

// The architecture and replay capacity of the seed runs (tests/fuzz/make-checkpoint-seeds).
constexpr const char* kArchitecture = "mlp-v1 in=14 hidden=8 act=relu head=q actions=5";
constexpr int64_t kReplayCapacity = 64;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string source = "fuzz-input.wstate";
  std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  if ((data[0] & 1) && bytes.size() >= sizeof(uint32_t)) {
    const size_t at = bytes.size() - sizeof(uint32_t);
    const uint32_t crc = nn::Crc32(bytes.data(), at);
    std::memcpy(bytes.data() + at, &crc, sizeof(crc));
  }
  static const nn::NetworkSpec spec = nn::NetworkSpec::Parse(kArchitecture);
  try {
    const StateFile file = StateFile::Decode(bytes, source);
    auto learner = MakeQLearner("ddqn", DqnOptions{}, spec, nn::Init::kHe, 1);
    RestoreQLearner(file, learner.get());
    std::mt19937_64 rng;
    RestoreRng(file, "rng.sample", &rng);
    if (file.Has("replay")) {
      ReplayOptions options;
      options.capacity = kReplayCapacity;
      options.prioritized = (data[0] & 2) != 0;
      ReplayBuffer replay(spec.obs_dim, options);
      RestoreReplay(file, spec.num_actions, &replay);
    }
  } catch (const nn::CheckpointError& e) {
    if (std::string(e.what()).find(source) == std::string::npos) std::abort();  // name the file
  }
  return 0;
}
