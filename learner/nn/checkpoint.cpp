#include "learner/nn/checkpoint.h"

#include <array>
#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/run_dir.h"

namespace wingman::learner::nn {
namespace {

constexpr char kMagic[8] = {'W', 'N', 'G', 'M', 'N', 'E', 'T', '\0'};

std::array<uint32_t, 256> MakeCrcTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t n = 0; n < 256; ++n) {
    uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}

template <class T>
void Put(std::string& out, T value) {  // little-endian on the x86-64/ARM64 targets we build for
  static_assert(std::endian::native == std::endian::little);
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

class Reader {
 public:
  Reader(const std::string& bytes, const std::string& source) : bytes_(bytes), source_(source) {}
  template <class T>
  T Get(const char* what) {
    T value;
    Need(sizeof(T), what);
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string GetString(uint64_t n, const char* what) {
    Need(n, what);
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  void Need(uint64_t n, const char* what) const {
    if (n > bytes_.size() - pos_) {
      throw CheckpointError("checkpoint '" + source_ + "' is truncated: " + std::to_string(n) +
                            " bytes of " + what + " needed at offset " + std::to_string(pos_) +
                            ", the file has " + std::to_string(bytes_.size()) + " bytes");
    }
  }
  size_t pos() const { return pos_; }

 private:
  const std::string& bytes_;
  const std::string& source_;
  size_t pos_ = 0;
};

}  // namespace

uint32_t Crc32(const void* data, size_t size, uint32_t crc) {
  static const std::array<uint32_t, 256> table = MakeCrcTable();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

namespace {

std::string Encode(const std::string& arch, std::span<const float> params,
                   const std::string& metadata) {
  std::string out;
  out.reserve(32 + arch.size() + metadata.size() + params.size() * sizeof(float));
  out.append(kMagic, sizeof(kMagic));
  Put<uint32_t>(out, kCheckpointVersion);
  Put<uint32_t>(out, static_cast<uint32_t>(arch.size()));
  out.append(arch);
  Put<uint32_t>(out, static_cast<uint32_t>(metadata.size()));
  out.append(metadata);
  Put<uint64_t>(out, params.size());
  out.append(reinterpret_cast<const char*>(params.data()), params.size() * sizeof(float));
  Put<uint32_t>(out, Crc32(out.data(), out.size()));
  return out;
}

// Parameter count of the architecture a checkpoint names: "ac-v1 ..." (actor-critic) or the
// Q-network's "mlp-v1 ...". Throws std::invalid_argument for an unknown or malformed one.
int64_t ParameterCountOf(const std::string& arch) {
  if (arch.rfind("ac-", 0) == 0) return ActorCriticSpec::Parse(arch).ParameterCount();
  return NetworkSpec::Parse(arch).ParameterCount();
}

}  // namespace

std::string EncodeCheckpoint(const QNetwork& net, const std::string& metadata) {
  return Encode(net.spec().ToString(), net.parameters(), metadata);
}

std::string EncodeCheckpoint(const ActorCritic& net, const std::string& metadata) {
  return Encode(net.spec().ToString(), net.parameters(), metadata);
}

void SaveCheckpoint(const std::filesystem::path& path, const ActorCritic& net,
                    const std::string& metadata) {
  WriteFileAtomic(path, EncodeCheckpoint(net, metadata));
}

void LoadCheckpoint(const std::filesystem::path& path, ActorCritic* net) {
  Checkpoint ckpt = ReadCheckpoint(path);
  const std::string expected = net->spec().ToString();
  if (ckpt.architecture != expected) {
    throw CheckpointError("checkpoint '" + path.string() + "' is of architecture '" +
                          ckpt.architecture + "', expected '" + expected + "'");
  }
  net->SetParameters(ckpt.params);
}

void SaveCheckpoint(const std::filesystem::path& path, const QNetwork& net,
                    const std::string& metadata) {
  WriteFileAtomic(path, EncodeCheckpoint(net, metadata));
}

Checkpoint DecodeCheckpoint(const std::string& bytes, const std::string& source) {
  Reader r(bytes, source);
  const std::string magic = r.GetString(sizeof(kMagic), "magic");
  if (std::memcmp(magic.data(), kMagic, sizeof(kMagic)) != 0) {
    throw CheckpointError("'" + source + "' is not a Wingman network checkpoint (bad magic)");
  }
  const auto version = r.Get<uint32_t>("version");
  if (version != kCheckpointVersion) {
    throw CheckpointError("checkpoint '" + source + "' has format version " +
                          std::to_string(version) + ", this build reads version " +
                          std::to_string(kCheckpointVersion));
  }
  Checkpoint ckpt;
  ckpt.architecture = r.GetString(r.Get<uint32_t>("architecture length"), "architecture");
  ckpt.metadata = r.GetString(r.Get<uint32_t>("metadata length"), "metadata");
  const auto count = r.Get<uint64_t>("parameter count");
  if (count > bytes.size()) r.Need(bytes.size() + 1, "parameters");  // no overflow below
  r.Need(count * sizeof(float) + sizeof(uint32_t), "parameters and CRC");
  const size_t params_at = r.pos();
  const size_t crc_at = params_at + count * sizeof(float);
  uint32_t stored_crc;
  std::memcpy(&stored_crc, bytes.data() + crc_at, sizeof(stored_crc));
  if (crc_at + sizeof(uint32_t) != bytes.size()) {
    throw CheckpointError("checkpoint '" + source + "' has " +
                          std::to_string(bytes.size() - crc_at - sizeof(uint32_t)) +
                          " unexpected trailing bytes");
  }
  if (Crc32(bytes.data(), crc_at) != stored_crc) {
    throw CheckpointError("checkpoint '" + source + "' is corrupt: CRC-32 mismatch");
  }
  int64_t needed = 0;
  try {
    needed = ParameterCountOf(ckpt.architecture);
  } catch (const std::exception& e) {
    throw CheckpointError("checkpoint '" + source + "': " + e.what());
  }
  if (static_cast<int64_t>(count) != needed) {
    throw CheckpointError("checkpoint '" + source + "' holds " + std::to_string(count) +
                          " parameters, its architecture '" + ckpt.architecture + "' needs " +
                          std::to_string(needed));
  }
  ckpt.params.resize(count);
  std::memcpy(ckpt.params.data(), bytes.data() + params_at, count * sizeof(float));
  return ckpt;
}

Checkpoint ReadCheckpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError("cannot open checkpoint '" + path.string() + "'");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return DecodeCheckpoint(buffer.str(), path.string());
}

void LoadCheckpoint(const std::filesystem::path& path, QNetwork* net) {
  Checkpoint ckpt = ReadCheckpoint(path);
  const std::string expected = net->spec().ToString();
  if (ckpt.architecture != expected) {
    throw CheckpointError("checkpoint '" + path.string() + "' is of architecture '" +
                          ckpt.architecture + "', expected '" + expected + "'");
  }
  net->SetParameters(ckpt.params);
}

}  // namespace wingman::learner::nn
