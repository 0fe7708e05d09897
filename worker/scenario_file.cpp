#include "worker/scenario_file.h"

#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

namespace wingman::worker {
namespace {

constexpr char kMagic[8] = {'W', 'G', 'S', 'C', 'E', 'N', '0', '1'};
constexpr char kEnd[8] = {'W', 'G', 'S', 'C', 'E', 'N', 'D', '.'};
constexpr uint32_t kMaxMaps = 4096, kMaxMasters = 64, kMaxString = 4096;
constexpr int kMaxSide = 1 << 14;

class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
  void Bytes(const void* p, size_t n) { out_.write(static_cast<const char*>(p), static_cast<std::streamsize>(n)); }
  template <class T>
  void Pod(T v) { Bytes(&v, sizeof v); }
  void Str(const std::string& s) {
    Pod(static_cast<uint32_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  void Vec(const Eigen::Vector3d& v) { Bytes(v.data(), 3 * sizeof(double)); }
  void PathOf(const planner::Path& p) {
    Pod(static_cast<uint32_t>(p.size()));
    for (const auto& v : p) Vec(v);
  }

 private:
  std::ostream& out_;
};

class Reader {
 public:
  Reader(std::istream& in, std::string where) : in_(in), where_(std::move(where)) {
    const std::streampos start = in_.tellg();
    in_.seekg(0, std::ios::end);
    const std::streampos end = in_.tellg();
    in_.seekg(start);
    if (start < 0 || end < start) Fail("is not a seekable file");
    size_ = static_cast<uint64_t>(end - start);
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw ScenarioFileError(where_ + ": byte " + std::to_string(offset_) + ": " + what);
  }
  void Bytes(void* p, uint64_t n, const char* what) {
    if (n > size_ - offset_) {
      Fail(std::string(what) + ": needs " + std::to_string(n) + " bytes, the file has " +
           std::to_string(size_ - offset_) + " left (truncated?)");
    }
    in_.read(static_cast<char*>(p), static_cast<std::streamsize>(n));
    if (!in_) Fail(std::string("could not read ") + what);
    offset_ += n;
  }
  template <class T>
  T Pod(const char* what) {
    T v;
    Bytes(&v, sizeof v, what);
    return v;
  }
  // A count of items of `item_bytes` each that the rest of the file can hold, at most `max`.
  uint32_t Count(const char* what, uint64_t item_bytes, uint64_t max) {
    const uint32_t n = Pod<uint32_t>(what);
    if (n > max || n * item_bytes > size_ - offset_) {
      Fail(std::string(what) + " = " + std::to_string(n) + ": more than the file can hold (" +
           std::to_string(size_ - offset_) + " bytes left, at most " + std::to_string(max) + ")");
    }
    return n;
  }
  std::string Str(const char* what) {
    std::string s(Count(what, 1, kMaxString), '\0');
    Bytes(s.data(), s.size(), what);
    return s;
  }
  double Finite(const char* what) {
    const double v = Pod<double>(what);
    if (!std::isfinite(v)) Fail(std::string(what) + " is " + std::to_string(v));
    return v;
  }
  Eigen::Vector3d Vec(const char* what) {
    Eigen::Vector3d v;
    Bytes(v.data(), 3 * sizeof(double), what);
    if (!v.allFinite()) Fail(std::string(what) + " is not finite");
    return v;
  }
  planner::Path PathOf(const char* what) {
    planner::Path p(Count(what, 3 * sizeof(double), UINT32_MAX));
    for (auto& v : p) v = Vec(what);
    return p;
  }
  uint64_t offset() const { return offset_; }
  uint64_t size() const { return size_; }

 private:
  std::istream& in_;
  std::string where_;
  uint64_t offset_ = 0, size_ = 0;
};

}  // namespace

void WriteScenarios(const std::vector<planner::Scenario>& scenarios, std::ostream& out) {
  std::map<const planner::VoxelMap*, uint32_t> map_index;
  std::map<const planner::ScalarField*, uint32_t> field_index;
  std::vector<const planner::VoxelMap*> maps;
  std::vector<const planner::ScalarField*> fields;
  for (size_t i = 0; i < scenarios.size(); ++i) {
    const planner::Scenario& s = scenarios[i];
    if (!s.map || !s.clearance) {
      throw ScenarioFileError("scenario " + std::to_string(i) + " has no " +
                              (s.map ? "clearance field" : "map"));
    }
    if (map_index.emplace(s.map.get(), maps.size()).second) maps.push_back(s.map.get());
    if (field_index.emplace(s.clearance.get(), fields.size()).second) fields.push_back(s.clearance.get());
  }
  Writer w(out);
  w.Bytes(kMagic, sizeof kMagic);
  w.Pod(static_cast<uint32_t>(maps.size()));
  for (const planner::VoxelMap* m : maps) {
    w.Pod(int32_t{m->nx()}), w.Pod(int32_t{m->ny()}), w.Pod(int32_t{m->nz()});
    w.Pod(m->cell_size());
    w.Bytes(m->occupancy().data(), m->occupancy().size());
  }
  w.Pod(static_cast<uint32_t>(fields.size()));
  for (const planner::ScalarField* f : fields) {
    w.Pod(int32_t{f->nx}), w.Pod(int32_t{f->ny}), w.Pod(int32_t{f->nz});
    w.Bytes(f->values.data(), f->values.size() * sizeof(float));
  }
  w.Pod(static_cast<uint32_t>(scenarios.size()));
  for (const planner::Scenario& s : scenarios) {
    w.Pod(map_index.at(s.map.get()));
    w.Pod(field_index.at(s.clearance.get()));
    w.Str(s.map_id);
    w.Vec(s.start), w.Vec(s.goal);
    w.Pod(static_cast<uint8_t>(s.place));
    w.Vec(s.conflict_point);
    w.Pod(s.conflict_arclength);
    w.PathOf(s.slave_path);
    w.PathOf(s.slave_raw_path);
    w.Pod(static_cast<uint32_t>(s.masters.size()));
    for (const planner::MasterTrack& m : s.masters) {
      w.PathOf(m.path);
      w.Pod(m.speed), w.Pod(m.start_offset);
    }
  }
  w.Bytes(kEnd, sizeof kEnd);
  if (!out) throw ScenarioFileError("could not write the scenario file");
}

void WriteScenarioFile(const std::vector<planner::Scenario>& scenarios, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw ScenarioFileError(path + ": cannot open for writing");
  WriteScenarios(scenarios, out);
  out.flush();
  if (!out) throw ScenarioFileError(path + ": write failed");
}

std::vector<planner::Scenario> ReadScenarios(std::istream& in, const std::string& where) {
  Reader r(in, where);
  char magic[sizeof kMagic];
  r.Bytes(magic, sizeof magic, "the header");
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) {
    r.Fail("not a Wingman scenario file (no " + std::string(kMagic, sizeof kMagic) + " header)");
  }
  auto side = [&](const char* what) {
    const int32_t n = r.Pod<int32_t>(what);
    if (n < 1 || n > kMaxSide) r.Fail(std::string(what) + " = " + std::to_string(n) + ", not in [1, 16384]");
    return n;
  };
  std::vector<std::shared_ptr<const planner::VoxelMap>> maps(r.Count("maps", 4 * 3 + 8, kMaxMaps));
  for (auto& m : maps) {
    const int nx = side("map nx"), ny = side("map ny"), nz = side("map nz");
    const double cell = r.Finite("map cell size");
    if (!(cell > 0)) r.Fail("map cell size is " + std::to_string(cell));
    auto map = std::make_shared<planner::VoxelMap>(nx, ny, nz, cell);
    r.Bytes(map->occupancy().data(), map->occupancy().size(), "map occupancy");
    for (uint8_t& c : map->occupancy()) {
      if (c > 1) r.Fail("map occupancy holds " + std::to_string(c) + " (cells are 0 or 1)");
    }
    m = std::move(map);
  }
  std::vector<std::shared_ptr<const planner::ScalarField>> fields(r.Count("fields", 4 * 3, kMaxMaps));
  for (auto& f : fields) {
    auto field = std::make_shared<planner::ScalarField>();
    field->nx = side("field nx"), field->ny = side("field ny"), field->nz = side("field nz");
    field->values.resize(static_cast<size_t>(field->nx) * field->ny * field->nz);
    r.Bytes(field->values.data(), field->values.size() * sizeof(float), "field values");
    for (float v : field->values) {
      if (std::isnan(v) || v < 0) r.Fail("a clearance value is " + std::to_string(v));
    }
    f = std::move(field);
  }
  // The smallest scenario: 2 indices, an empty map id, 4 vectors, a place, 1 double, 3 counts.
  std::vector<planner::Scenario> out(r.Count("scenarios", 4 * 2 + 4 + 4 * 24 + 1 + 8 + 3 * 4, UINT32_MAX));
  for (size_t i = 0; i < out.size(); ++i) {
    planner::Scenario& s = out[i];
    const uint32_t mi = r.Pod<uint32_t>("map index"), fi = r.Pod<uint32_t>("field index");
    if (mi >= maps.size()) r.Fail("scenario " + std::to_string(i) + ": map index " + std::to_string(mi) + " of " + std::to_string(maps.size()));
    if (fi >= fields.size()) r.Fail("scenario " + std::to_string(i) + ": field index " + std::to_string(fi) + " of " + std::to_string(fields.size()));
    s.map = maps[mi];
    s.clearance = fields[fi];
    if (s.clearance->nx != s.map->nx() || s.clearance->ny != s.map->ny() || s.clearance->nz != s.map->nz()) {
      r.Fail("scenario " + std::to_string(i) + ": its clearance field is not the size of its map");
    }
    s.map_id = r.Str("map id");
    s.start = r.Vec("start");
    s.goal = r.Vec("goal");
    const uint8_t place = r.Pod<uint8_t>("conflict place");
    if (place > static_cast<uint8_t>(planner::ConflictPlace::kNearGoal)) {
      r.Fail("scenario " + std::to_string(i) + ": conflict place " + std::to_string(place));
    }
    s.place = static_cast<planner::ConflictPlace>(place);
    s.conflict_point = r.Vec("conflict point");
    s.conflict_arclength = r.Finite("conflict arc length");
    s.slave_path = r.PathOf("slave path");
    s.slave_raw_path = r.PathOf("raw slave path");
    s.masters.resize(r.Count("masters", 4 + 16, kMaxMasters));
    for (planner::MasterTrack& m : s.masters) {
      m.path = r.PathOf("master path");
      m.speed = r.Finite("master speed");
      m.start_offset = r.Finite("master start offset");
    }
  }
  char end[sizeof kEnd];
  r.Bytes(end, sizeof end, "the end marker");
  if (std::memcmp(end, kEnd, sizeof kEnd) != 0) r.Fail("no end marker after the last scenario");
  if (r.offset() != r.size()) r.Fail(std::to_string(r.size() - r.offset()) + " bytes after the end marker");
  return out;
}

std::vector<planner::Scenario> ReadScenarioFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioFileError(path + ": cannot open");
  return ReadScenarios(in, path);
}

int WriteScenarioMemoryFile(const std::vector<planner::Scenario>& scenarios) {
  const int fd = ::memfd_create("wingman-scenarios", 0);
  if (fd < 0) throw ScenarioFileError(std::string("memfd_create: ") + std::strerror(errno));
  try {
    WriteScenarioFile(scenarios, "/proc/self/fd/" + std::to_string(fd));
  } catch (const ScenarioFileError&) {
    ::close(fd);
    throw;
  }
  return fd;
}

std::vector<planner::Scenario> TakeScenarioFile(int fd) {
  std::vector<planner::Scenario> scenarios = ReadScenarioFile("/proc/self/fd/" + std::to_string(fd));
  ::close(fd);
  return scenarios;
}

}  // namespace wingman::worker
