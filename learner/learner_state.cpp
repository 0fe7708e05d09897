#include "learner/learner_state.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "common/run_dir.h"

namespace wingman::learner {
namespace {

namespace fs = std::filesystem;
using nn::CheckpointError;

constexpr char kStateMagic[8] = {'W', 'N', 'G', 'M', 'S', 'T', 'A', '\0'};
constexpr uint32_t kMaxSections = 64;
constexpr uint32_t kMaxNameLength = 64;

template <class T>
void PutLe(std::string& out, T value) {
  static_assert(std::endian::native == std::endian::little);
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}
void PutFloats(std::string& out, std::span<const float> v) {
  out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
}

// Bounds-checked little-endian reads; every failure names the source, the offset and the field.
class In {
 public:
  In(std::string_view bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}
  void Need(uint64_t n, const std::string& what) const {
    if (n > bytes_.size() - pos_) {
      throw CheckpointError("checkpoint '" + source_ + "' is truncated: " + std::to_string(n) +
                            " bytes of " + what + " needed at offset " + std::to_string(pos_) +
                            ", " + std::to_string(bytes_.size() - pos_) + " left");
    }
  }
  template <class T>
  T Get(const std::string& what) {
    Need(sizeof(T), what);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string GetString(uint64_t n, const std::string& what) {
    Need(n, what);
    std::string s(bytes_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  std::vector<float> GetFloats(uint64_t n, const std::string& what) {
    if (n > (bytes_.size() - pos_) / sizeof(float)) Need(bytes_.size() + 1, what);
    std::vector<float> v(n);
    std::memcpy(v.data(), bytes_.data() + pos_, n * sizeof(float));
    pos_ += n * sizeof(float);
    return v;
  }
  size_t pos() const { return pos_; }
  size_t left() const { return bytes_.size() - pos_; }

 private:
  std::string_view bytes_;
  std::string source_;
  size_t pos_ = 0;
};

std::string Floats(std::span<const float> v) {
  std::string out;
  PutFloats(out, v);
  return out;
}

// A section of exactly `count` floats, all finite.
std::vector<float> ParamsSection(const StateFile& file, const std::string& name, int64_t count) {
  const std::string& bytes = file.Get(name);
  if (bytes.size() != static_cast<uint64_t>(count) * sizeof(float)) {
    throw CheckpointError("checkpoint '" + file.source() + "': section '" + name + "' holds " +
                          std::to_string(bytes.size()) + " bytes, the network needs " +
                          std::to_string(count) + " float32 parameters");
  }
  std::vector<float> v(count);
  std::memcpy(v.data(), bytes.data(), bytes.size());
  for (float x : v) {
    if (!std::isfinite(x)) {
      throw CheckpointError("checkpoint '" + file.source() + "': section '" + name +
                            "' holds a non-finite parameter");
    }
  }
  return v;
}

}  // namespace

void StateFile::Put(const std::string& name, std::string bytes) {
  for (auto& [n, b] : sections_) {
    if (n == name) {
      b = std::move(bytes);
      return;
    }
  }
  sections_.emplace_back(name, std::move(bytes));
}

bool StateFile::Has(const std::string& name) const {
  return std::any_of(sections_.begin(), sections_.end(),
                     [&](const auto& s) { return s.first == name; });
}

const std::string& StateFile::Get(const std::string& name) const {
  for (const auto& [n, b] : sections_) {
    if (n == name) return b;
  }
  throw CheckpointError("checkpoint '" + source_ + "' has no section '" + name + "'");
}

std::string StateFile::Encode() const {
  std::string out(kStateMagic, sizeof(kStateMagic));
  PutLe<uint32_t>(out, kStateVersion);
  PutLe<uint32_t>(out, static_cast<uint32_t>(sections_.size()));
  for (const auto& [name, bytes] : sections_) {
    PutLe<uint32_t>(out, static_cast<uint32_t>(name.size()));
    out.append(name);
    PutLe<uint64_t>(out, bytes.size());
    out.append(bytes);
  }
  PutLe<uint32_t>(out, nn::Crc32(out.data(), out.size()));
  return out;
}

StateFile StateFile::Decode(const std::string& bytes, const std::string& source) {
  In in(bytes, source);
  if (in.GetString(sizeof(kStateMagic), "magic") != std::string(kStateMagic, sizeof(kStateMagic))) {
    throw CheckpointError("'" + source +
                          "' is not a Wingman training-state checkpoint (bad magic)");
  }
  const auto version = in.Get<uint32_t>("version");
  if (version != kStateVersion) {
    throw CheckpointError("checkpoint '" + source + "' has training-state format version " +
                          std::to_string(version) + ", this build reads version " +
                          std::to_string(kStateVersion));
  }
  // The CRC first: a torn or corrupted file is reported as such, whatever its lengths say.
  if (bytes.size() < in.pos() + sizeof(uint32_t)) in.Need(bytes.size() + 1, "CRC");
  const size_t crc_at = bytes.size() - sizeof(uint32_t);
  uint32_t stored;
  std::memcpy(&stored, bytes.data() + crc_at, sizeof(stored));
  if (nn::Crc32(bytes.data(), crc_at) != stored) {
    throw CheckpointError("checkpoint '" + source + "' is torn or corrupt: CRC-32 mismatch over " +
                          std::to_string(crc_at) + " bytes");
  }
  In body(std::string_view(bytes).substr(0, crc_at), source);
  body.GetString(in.pos(), "header");
  const auto count = body.Get<uint32_t>("section count");
  if (count > kMaxSections) {
    throw CheckpointError("checkpoint '" + source + "' declares " + std::to_string(count) +
                          " sections (at most " + std::to_string(kMaxSections) + ")");
  }
  StateFile file;
  file.source_ = source;
  std::set<std::string> seen;
  for (uint32_t k = 0; k < count; ++k) {
    const auto name_length = body.Get<uint32_t>("section name length");
    if (name_length == 0 || name_length > kMaxNameLength) {
      throw CheckpointError("checkpoint '" + source + "': section " + std::to_string(k) +
                            " has a name of " + std::to_string(name_length) + " bytes at offset " +
                            std::to_string(body.pos()) + " (1.." + std::to_string(kMaxNameLength) +
                            ")");
    }
    std::string name = body.GetString(name_length, "section name");
    if (!seen.insert(name).second) {
      throw CheckpointError("checkpoint '" + source + "': section '" + name + "' appears twice");
    }
    const auto size = body.Get<uint64_t>("size of section '" + name + "'");
    file.sections_.emplace_back(std::move(name), body.GetString(size, "section data"));
  }
  if (body.left() != 0) {
    throw CheckpointError("checkpoint '" + source + "' has " + std::to_string(body.left()) +
                          " unexpected bytes after its sections at offset " +
                          std::to_string(body.pos()));
  }
  return file;
}

StateFile StateFile::Read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError("cannot open checkpoint '" + path.string() + "'");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return Decode(buffer.str(), path.string());
}

namespace {

void PutOptimizer(const nn::Optimizer& opt, StateFile* file) {
  std::string o;
  PutLe<int64_t>(o, opt.steps());
  PutLe<uint64_t>(o, opt.first_moment().size());
  PutFloats(o, opt.first_moment());
  PutLe<uint64_t>(o, opt.second_moment().size());
  PutFloats(o, opt.second_moment());
  file->Put("optimizer", std::move(o));
}

void RestoreOptimizer(const StateFile& file, nn::Optimizer* opt) {
  In o(file.Get("optimizer"), file.source() + "' section 'optimizer");
  const auto steps = o.Get<int64_t>("optimizer step");
  const std::vector<float> m = o.GetFloats(o.Get<uint64_t>("moment size"), "first moment");
  const std::vector<float> v = o.GetFloats(o.Get<uint64_t>("moment size"), "second moment");
  if (o.left() != 0) {
    throw CheckpointError("checkpoint '" + file.source() + "': trailing bytes in section 'optimizer'");
  }
  try {
    opt->SetState(steps, m, v);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError("checkpoint '" + file.source() + "': " + e.what());
  }
}

void PutIdentity(const std::string& architecture, const std::string& name, StateFile* file) {
  file->Put("learner.architecture", architecture);
  file->Put("learner.name", name);
}

void CheckIdentity(const StateFile& file, const std::string& architecture,
                   const std::string& name) {
  const std::string& arch = file.Get("learner.architecture");
  if (arch != architecture) {
    throw CheckpointError("checkpoint '" + file.source() + "' is of architecture '" + arch +
                          "', expected '" + architecture + "'");
  }
  if (file.Get("learner.name") != name) {
    throw CheckpointError("checkpoint '" + file.source() + "' is of learner '" +
                          file.Get("learner.name") + "', this run trains '" + name + "'");
  }
}

// `n` u64 counters of section "learner.counters", exactly.
std::vector<uint64_t> Counters(const StateFile& file, size_t n) {
  In c(file.Get("learner.counters"), file.source() + "' section 'learner.counters");
  std::vector<uint64_t> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = c.Get<uint64_t>("counter " + std::to_string(i));
  if (c.left() != 0) {
    throw CheckpointError("checkpoint '" + file.source() +
                          "': trailing bytes in section 'learner.counters'");
  }
  return out;
}

void PutCounters(std::initializer_list<uint64_t> values, StateFile* file) {
  std::string c;
  for (uint64_t v : values) PutLe<uint64_t>(c, v);
  file->Put("learner.counters", std::move(c));
}

}  // namespace

void PutQLearner(const QLearner& learner, StateFile* file) {
  PutIdentity(learner.online().spec().ToString(), learner.name(), file);
  file->Put("online", Floats(learner.online().parameters()));
  file->Put("target", Floats(learner.target().parameters()));
  PutOptimizer(learner.optimizer(), file);
  PutCounters({learner.updates(), learner.rejected_batches()}, file);
}

void RestoreQLearner(const StateFile& file, QLearner* learner) {
  CheckIdentity(file, learner->online().spec().ToString(), learner->name());
  const int64_t P = learner->online().parameter_count();
  const std::vector<float> online = ParamsSection(file, "online", P);
  const std::vector<float> target = ParamsSection(file, "target", P);
  const std::vector<uint64_t> c = Counters(file, 2);  // updates, rejected
  RestoreOptimizer(file, &learner->mutable_optimizer());
  learner->online().SetParameters(online);
  learner->SetTargetParameters(target);
  learner->SetCounters(c[0], c[1]);
}

void PutA3cLearner(const A3cLearner& learner, StateFile* file) {
  PutIdentity(learner.network().spec().ToString(), "a3c", file);
  file->Put("online", Floats(learner.network().parameters()));
  PutOptimizer(learner.optimizer(), file);
  PutCounters({learner.version(), learner.rejected()}, file);
}

void RestoreA3cLearner(const StateFile& file, A3cLearner* learner) {
  CheckIdentity(file, learner->network().spec().ToString(), "a3c");
  const std::vector<float> online =
      ParamsSection(file, "online", learner->network().parameter_count());
  const std::vector<uint64_t> c = Counters(file, 2);  // version, rejected
  RestoreOptimizer(file, &learner->mutable_optimizer());
  learner->network().SetParameters(online);
  learner->SetCounters(c[0], c[1]);
}

void PutPpoLearner(const PpoLearner& learner, StateFile* file) {
  PutIdentity(learner.network().spec().ToString(), "ppo", file);
  file->Put("online", Floats(learner.network().parameters()));
  PutOptimizer(learner.optimizer(), file);
  PutCounters({learner.version(), learner.rejected(), learner.stale(), learner.max_stale_lag()},
              file);
  PutRng("rng.minibatch", learner.rng(), file);
}

void RestorePpoLearner(const StateFile& file, PpoLearner* learner) {
  CheckIdentity(file, learner->network().spec().ToString(), "ppo");
  const std::vector<float> online =
      ParamsSection(file, "online", learner->network().parameter_count());
  const std::vector<uint64_t> c = Counters(file, 4);  // version, rejected, stale, max stale lag
  RestoreOptimizer(file, &learner->mutable_optimizer());
  RestoreRng(file, "rng.minibatch", &learner->mutable_rng());
  learner->network().SetParameters(online);
  learner->SetCounters(c[0], c[2], c[1], c[3]);
}

void PutRng(const std::string& name, const std::mt19937_64& rng, StateFile* file) {
  std::ostringstream os;
  os << rng;
  file->Put(name, os.str());
}

void RestoreRng(const StateFile& file, const std::string& name, std::mt19937_64* rng) {
  std::istringstream is(file.Get(name));
  std::mt19937_64 r;
  is >> r;
  if (!is) {
    throw CheckpointError("checkpoint '" + file.source() + "': section '" + name +
                          "' is not a std::mt19937_64 state");
  }
  *rng = r;
}

void PutReplay(const ReplayBuffer& replay, StateFile* file) {
  file->Put("replay", replay.Serialize());
}

void RestoreReplay(const StateFile& file, int32_t num_actions, ReplayBuffer* replay) {
  try {
    replay->Restore(file.Get("replay"), num_actions);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError("checkpoint '" + file.source() + "': " + e.what());
  }
}

fs::path StatePath(const fs::path& dir, uint64_t updates) {
  char name[64];
  std::snprintf(name, sizeof(name), "state-%012llu.wstate",
                static_cast<unsigned long long>(updates));
  return dir / name;
}

std::vector<fs::path> ListStateCheckpoints(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() == 25 && name.rfind("state-", 0) == 0 && name.ends_with(".wstate")) {
      out.push_back(entry.path());
    }
  }
  // Zero-padded numbers: the name order is the update order.
  std::sort(out.begin(), out.end(), std::greater<>());
  return out;
}

fs::path WriteStateCheckpoint(const fs::path& dir, uint64_t updates, const StateFile& file,
                              int keep) {
  const fs::path path = StatePath(dir, updates);
  WriteFileAtomic(path, file.Encode());
  const std::vector<fs::path> all = ListStateCheckpoints(dir);
  for (size_t i = std::max(keep, 1); i < all.size(); ++i) {
    std::error_code ec;
    fs::remove(all[i], ec);
  }
  return path;
}

std::optional<FoundState> FindLatestState(const fs::path& dir, std::vector<std::string>* skipped) {
  for (const fs::path& path : ListStateCheckpoints(dir)) {
    try {
      FoundState found{path, StateFile::Read(path), *skipped};
      return found;
    } catch (const CheckpointError& e) {
      skipped->push_back(e.what());
    }
  }
  return std::nullopt;
}

int RemoveStaleTemporaries(const fs::path& dir) {
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const size_t at = name.rfind(".tmp.");
    if (at == std::string::npos) continue;
    const std::string pid = name.substr(at + 5);
    if (pid.empty() || pid.size() > 9 || pid.find_first_not_of("0123456789") != std::string::npos)
      continue;
    if (std::stol(pid) == ::getpid() || fs::exists("/proc/" + pid)) continue;  // being written
    if (fs::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

}  // namespace wingman::learner
