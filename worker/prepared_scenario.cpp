#include "worker/prepared_scenario.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <utility>
#include <sstream>
#include <stdexcept>

#include "worker/observation.h"

namespace wingman::worker {
namespace {

constexpr double kTableSpacing = 0.125;  // cells between arc-table entries
constexpr double kMeetSpacing = 0.5;     // cells between samples of the closest-approach search

std::string Vec(const Eigen::Vector3d& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

uint64_t HashMasters(const std::vector<const planner::Path*>& paths, int nx, int ny, int nz) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, size_t bytes) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  const int dims[3] = {nx, ny, nz};
  mix(dims, sizeof(dims));
  for (const planner::Path* path : paths) {
    const size_t n = path->size();
    mix(&n, sizeof(n));
    for (const auto& p : *path) mix(p.data(), 3 * sizeof(double));
  }
  return h;
}

// Where the master's track and the slave's path, flown straight (theta = 0) at speed v, come
// closest: the master's arc length there and the slave's step there.
struct Meeting {
  double master_s, slave_step;
};
Meeting ClosestApproach(const ArcTable& slave, const ArcTable& master, double v) {
  const int ns = static_cast<int>(std::ceil(slave.length() / kMeetSpacing)) + 1;
  const int nm = static_cast<int>(std::ceil(master.length() / kMeetSpacing)) + 1;
  std::vector<Eigen::Vector3f> mp(nm);
  for (int j = 0; j < nm; ++j)
    mp[j] = master.At(static_cast<float>(std::min(j * kMeetSpacing, double(master.length()))));
  float best = std::numeric_limits<float>::infinity();
  double best_s = 0.0, best_m = 0.0;
  for (int i = 0; i < ns; ++i) {
    const double s = std::min(i * kMeetSpacing, double(slave.length()));
    const Eigen::Vector3f p = slave.At(static_cast<float>(s));
    for (int j = 0; j < nm; ++j) {
      const float d2 = (p - mp[j]).squaredNorm();
      if (d2 < best) {
        best = d2;
        best_s = s;
        best_m = std::min(j * kMeetSpacing, double(master.length()));
      }
    }
  }
  return {best_m, best_s / v};
}

}  // namespace

// ---- ArcTable -----------------------------------------------------------------------------------

ArcTable::ArcTable(const planner::Path& path, bool horizontal, double max_ds) {
  if (path.empty()) throw std::invalid_argument("ArcTable: the path has no points");
  const size_t m = path.size();
  std::vector<double> c(m, 0.0);  // cumulative arc length at each vertex
  for (size_t k = 1; k < m; ++k) {
    const Eigen::Vector3d d = path[k] - path[k - 1];
    c[k] = c[k - 1] + (horizontal ? std::hypot(d.x(), d.y()) : d.norm());
  }
  const double length = c.back();
  n_ = std::max(2, static_cast<int>(std::ceil(length / max_ds)) + 1);
  const double ds = length / (n_ - 1);
  length_ = static_cast<float>(length);
  inv_ds_ = length > 0 ? static_cast<float>(1.0 / ds) : 0.0f;
  xyz_.resize(3 * static_cast<size_t>(n_));
  size_t seg = 0;
  for (int j = 0; j < n_; ++j) {
    Eigen::Vector3d q;
    if (j == n_ - 1 || m == 1) {
      q = j == n_ - 1 ? path.back() : path.front();
    } else {
      const double s = j * ds;
      while (seg + 2 < m && c[seg + 1] <= s) ++seg;
      const double len = c[seg + 1] - c[seg];
      const double f = len > 0 ? std::clamp((s - c[seg]) / len, 0.0, 1.0) : 0.0;
      q = path[seg] + f * (path[seg + 1] - path[seg]);
    }
    for (int a = 0; a < 3; ++a) xyz_[3 * j + a] = static_cast<float>(q[a]);
  }
}

// ---- VerticalClearance --------------------------------------------------------------------------

VerticalClearance::VerticalClearance(const planner::VoxelMap& map)
    : nx_(map.nx()), ny_(map.ny()), nz_(map.nz()) {
  if (nz_ > 32000) {
    throw std::invalid_argument("VerticalClearance: nz = " + std::to_string(nz_) + " > 32000");
  }
  ceiling_.resize(map.cells());
  floor_.resize(map.cells());
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      int next = nz_;  // first occupied cell at or above k
      for (int k = nz_ - 1; k >= 0; --k) {
        if (map.Occupied(i, j, k)) next = k;
        ceiling_[map.Index(i, j, k)] = static_cast<int16_t>(next);
      }
      int prev = -1;  // last occupied cell at or below k
      for (int k = 0; k < nz_; ++k) {
        if (map.Occupied(i, j, k)) prev = k;
        floor_[map.Index(i, j, k)] = static_cast<int16_t>(prev);
      }
    }
  }
}

// ---- MasterPathField ----------------------------------------------------------------------------

PathTube::PathTube(const planner::Path& path, int nx, int ny, int nz, float exact_radius)
    : nx_(nx), ny_(ny), nz_(nz), exact_radius_(exact_radius) {
  if (path.empty()) throw std::invalid_argument("PathTube: a master path has no points");
  const size_t count = path.size() == 1 ? 1 : path.size() - 1;
  for (size_t k = 0; k < count; ++k) {
    const Eigen::Vector3d a = path[k];
    const Eigen::Vector3d d =
        path.size() == 1 ? Eigen::Vector3d::Zero().eval() : Eigen::Vector3d(path[k + 1] - a);
    ax_.push_back(float(a.x()));
    ay_.push_back(float(a.y()));
    az_.push_back(float(a.z()));
    dx_.push_back(float(d.x()));
    dy_.push_back(float(d.y()));
    dz_.push_back(float(d.z()));
    const double l2 = d.squaredNorm();
    inv_len2_.push_back(l2 > 0 ? float(1.0 / l2) : 0.0f);
  }
  constexpr float kHalfDiagonal = 0.8660254f;  // a point is this close to its cell's centre
  const float near_radius = exact_radius + kHalfDiagonal;
  // A near cell's candidates lie within near_radius + sqrt(3) of its centre.
  const float reach = near_radius + 2 * kHalfDiagonal;
  struct Hit {
    int64_t cell;
    float d2;
    int32_t segment;
  };
  std::vector<Hit> hits;
  for (int q = 0; q < static_cast<int>(ax_.size()); ++q) {
    const float x0 = std::min(ax_[q], ax_[q] + dx_[q]), x1 = std::max(ax_[q], ax_[q] + dx_[q]);
    const float y0 = std::min(ay_[q], ay_[q] + dy_[q]), y1 = std::max(ay_[q], ay_[q] + dy_[q]);
    const float z0 = std::min(az_[q], az_[q] + dz_[q]), z1 = std::max(az_[q], az_[q] + dz_[q]);
    const int i0 = std::max(0, int(std::ceil(x0 - reach))), i1 = std::min(nx - 1, int(std::floor(x1 + reach)));
    const int j0 = std::max(0, int(std::ceil(y0 - reach))), j1 = std::min(ny - 1, int(std::floor(y1 + reach)));
    const int k0 = std::max(0, int(std::ceil(z0 - reach))), k1 = std::min(nz - 1, int(std::floor(z1 + reach)));
    for (int k = k0; k <= k1; ++k) {
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) {
          float d2 = std::numeric_limits<float>::infinity();
          Eigen::Vector3f unused;
          Consider(q, Eigen::Vector3f(float(i), float(j), float(k)), &d2, &unused);
          if (d2 < reach * reach) {
            hits.push_back({i + int64_t(nx) * (j + int64_t(ny) * k), d2, q});
          }
        }
      }
    }
  }
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
    return a.cell != b.cell ? a.cell < b.cell : a.segment < b.segment;
  });
  list_begin_.push_back(0);
  for (size_t i = 0; i < hits.size();) {
    size_t end = i;
    float d2min = std::numeric_limits<float>::infinity();
    while (end < hits.size() && hits[end].cell == hits[i].cell) d2min = std::min(d2min, hits[end++].d2);
    const float dmin = std::sqrt(d2min);
    if (dmin < near_radius) {
      const float bound = (dmin + 2 * kHalfDiagonal) * (dmin + 2 * kHalfDiagonal);
      cells_.push_back(hits[i].cell);
      for (size_t h = i; h < end; ++h) {
        if (hits[h].d2 <= bound) candidates_.push_back(hits[h].segment);
      }
      list_begin_.push_back(static_cast<int32_t>(candidates_.size()));
    }
    i = end;
  }
}

void PathTube::Consider(int k, const Eigen::Vector3f& p, float* best, Eigen::Vector3f* best_q) const {
  const float wx = p.x() - ax_[k], wy = p.y() - ay_[k], wz = p.z() - az_[k];
  const float t = std::clamp((wx * dx_[k] + wy * dy_[k] + wz * dz_[k]) * inv_len2_[k], 0.0f, 1.0f);
  const float ex = wx - t * dx_[k], ey = wy - t * dy_[k], ez = wz - t * dz_[k];
  const float d2 = ex * ex + ey * ey + ez * ez;
  if (d2 < *best) {
    *best = d2;
    *best_q = Eigen::Vector3f(ax_[k] + t * dx_[k], ay_[k] + t * dy_[k], az_[k] + t * dz_[k]);
  }
}

int64_t PathTube::NearList(const Eigen::Vector3f& p) const {
  if (!(p.x() >= -0.5f && p.x() <= nx_ - 0.5f && p.y() >= -0.5f && p.y() <= ny_ - 0.5f &&
        p.z() >= -0.5f && p.z() <= nz_ - 0.5f)) {
    return kOutside;  // no cell holds it
  }
  const Eigen::Vector3i c = CellOf(p, nx_, ny_, nz_);
  const int64_t cell =
      c.x() + static_cast<int64_t>(nx_) * (c.y() + static_cast<int64_t>(ny_) * c.z());
  const auto it = std::lower_bound(cells_.begin(), cells_.end(), cell);
  if (it == cells_.end() || *it != cell) return kFar;
  return it - cells_.begin();
}

PathTube::Nearest PathTube::FromList(int64_t list, const Eigen::Vector3f& p) const {
  float best = std::numeric_limits<float>::infinity();
  Eigen::Vector3f best_q = Eigen::Vector3f::Zero();
  for (int32_t i = list_begin_[list]; i < list_begin_[list + 1]; ++i) {
    Consider(candidates_[i], p, &best, &best_q);
  }
  return {std::sqrt(best), best_q};
}

PathTube::Nearest PathTube::Query(const Eigen::Vector3f& p) const {
  const int64_t list = NearList(p);
  return list < 0 ? QueryExact(p) : FromList(list, p);
}

bool PathTube::Within(const Eigen::Vector3f& p, float r) const {
  if (!(r <= exact_radius_ - 0.01f)) return Query(p).distance < r;
  const int64_t list = NearList(p);
  if (list == kFar) return false;  // at least exact_radius from the path
  return (list < 0 ? QueryExact(p) : FromList(list, p)).distance < r;
}

PathTube::Nearest PathTube::QueryExact(const Eigen::Vector3f& p) const {
  float best = std::numeric_limits<float>::infinity();
  Eigen::Vector3f best_q = Eigen::Vector3f::Zero();
  for (int k = 0; k < static_cast<int>(ax_.size()); ++k) Consider(k, p, &best, &best_q);
  return {std::sqrt(best), best_q};
}

MasterPathField::MasterPathField(std::vector<std::shared_ptr<const PathTube>> tubes)
    : tubes_(std::move(tubes)) {
  if (tubes_.empty()) throw std::invalid_argument("MasterPathField: no master path given");
}

MasterPathField::MasterPathField(const std::vector<const planner::Path*>& paths, int nx, int ny,
                                 int nz, float exact_radius) {
  for (const planner::Path* path : paths) tubes_.push_back(std::make_shared<const PathTube>(*path, nx, ny, nz, exact_radius));
  if (tubes_.empty()) throw std::invalid_argument("MasterPathField: no master path given");
}

MasterPathField::Nearest MasterPathField::Query(const Eigen::Vector3f& p) const {
  Nearest best{std::numeric_limits<float>::infinity(), Eigen::Vector3f::Zero()};
  for (const auto& tube : tubes_) {
    const Nearest n = tube->Query(p);
    if (n.distance < best.distance) best = n;
  }
  return best;
}

bool MasterPathField::Within(const Eigen::Vector3f& p, float r) const {
  for (const auto& tube : tubes_) {
    if (tube->Within(p, r)) return true;
  }
  return false;
}

MasterPathField::Nearest MasterPathField::QueryExact(const Eigen::Vector3f& p) const {
  Nearest best{std::numeric_limits<float>::infinity(), Eigen::Vector3f::Zero()};
  for (const auto& tube : tubes_) {
    const Nearest n = tube->QueryExact(p);
    if (n.distance < best.distance) best = n;
  }
  return best;
}

// ---- EnvScenarios
// --------------------------------------------------------------------------------

void ValidateEnvOptions(const EnvOptions& o) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("env options: " + what); };
  auto range = [&](const char* name, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi)) {
      std::ostringstream os;
      os << "env." << name << " must be in [" << lo << ", " << hi << "], got " << v;
      fail(os.str());
    }
  };
  if (o.collision != "path" && o.collision != "dynamic") {
    fail("env.collision must be 'path' or 'dynamic', got '" + o.collision + "'");
  }
  if (o.observation != "thesis" && o.observation != "sensing" && o.observation != "local") {
    fail("env.observation must be 'thesis', 'sensing' or 'local', got '" + o.observation + "'");
  }
  if (o.master_speed_scale.size() != 2 || !(o.master_speed_scale[0] > 0.0) ||
      !(o.master_speed_scale[0] <= o.master_speed_scale[1])) {
    fail("env.master_speed_scale must be [lo, hi] with 0 < lo <= hi");
  }
  range("timing_jitter", o.timing_jitter, 0.0, 1000.0);
  range("sensing_noise", o.sensing_noise, 0.0, 100.0);
  range("sensing_delay", o.sensing_delay, 0, kMaxSensingDelay);
  range("sensing_miss", o.sensing_miss, 0.0, 1.0);
  range("path_fraction", o.path_fraction, 0.0, 1.0);
  if (o.master_timing != "meet" && o.master_timing != "scenario") {
    fail("env.master_timing must be 'meet' or 'scenario', got '" + o.master_timing + "'");
  }
  range("speed", o.speed, 0.05, 5.0);
  range("masters", o.masters, 0, kMaxMasters);
  range("goal_radius", o.goal_radius, 0.05, 10.0);
  range("building_radius", o.building_radius, 0.0, 5.0);
  range("master_separation", o.master_separation, 0.1, 20.0);
  range("reward_exponent", o.reward_exponent, 0.01, 10.0);
  range("max_steps", o.max_steps, 0, 1e6);
  range("sensing_range", o.sensing_range, 1.0, 1000.0);
  range("path_record_every", o.path_record_every, 1, 1000);
}

namespace {

// The trilinear interpolant of FieldView::Interpolate (clamped at the border) in double.
double InterpolateExact(const FieldView& f, double x, double y, double z) {
  auto axis = [](double v, int n, int* i0, int* step, double* t) {
    v = std::clamp(v, 0.0, static_cast<double>(n - 1));
    *i0 = std::min(static_cast<int>(v), std::max(n - 2, 0));
    *step = n > 1 ? 1 : 0;
    *t = v - *i0;
  };
  int i, j, k, di, dj, dk;
  double tx, ty, tz;
  axis(x, f.nx, &i, &di, &tx);
  axis(y, f.ny, &j, &dj, &ty);
  axis(z, f.nz, &k, &dk, &tz);
  auto v = [&](int a, int b, int c) { return static_cast<double>(f.values[f.Index(a, b, c)]); };
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  const double c00 = lerp(v(i, j, k), v(i + di, j, k), tx);
  const double c10 = lerp(v(i, j + dj, k), v(i + di, j + dj, k), tx);
  const double c01 = lerp(v(i, j, k + dk), v(i + di, j, k + dk), tx);
  const double c11 = lerp(v(i, j + dj, k + dk), v(i + di, j + dj, k + dk), tx);
  return lerp(lerp(c00, c10, ty), lerp(c01, c11, ty), tz);
}

}  // namespace

std::vector<uint8_t> BuildingCells(const FieldView& f, const uint8_t* occupancy, float radius) {
  const int64_t cells = f.Index(0, 0, f.nz);
  std::vector<uint8_t> out(static_cast<size_t>(cells), kCellNear);
  double largest = std::abs(static_cast<double>(radius));
  bool finite = std::isfinite(largest);
  for (int64_t i = 0; i < cells; ++i) {
    finite = finite && std::isfinite(f.values[i]);
    largest = std::max(largest, std::abs(static_cast<double>(f.values[i])));
  }
  // FieldView::Interpolate rounds seven lerps of values <= largest: about 15 ulp of it; the
  // margin is more than 100 of them.
  const double need = radius + 1e-5 * (largest + 1.0);
  // Half the cell plus CellOf's rounding (x + 1.5 in float: an ulp of the map size).
  const double half = 0.5 + 1e-3 + 1e-6 * std::max({f.nx, f.ny, f.nz});
  for (int k = 0; k < f.nz; ++k)
    for (int j = 0; j < f.ny; ++j)
      for (int i = 0; i < f.nx; ++i) {
        const int64_t c = f.Index(i, j, k);
        if (occupancy[c] != 0) {
          out[c] = kCellOccupied;
          continue;
        }
        // The interpolant is multilinear on each octant of the cell's box (the octants lie in
        // single interpolation cells), so its minimum over the box is at one of the 27 corners.
        bool free = finite;
        for (int dz = -1; free && dz <= 1; ++dz)
          for (int dy = -1; free && dy <= 1; ++dy)
            for (int dx = -1; free && dx <= 1; ++dx) {
              free = InterpolateExact(f, i + dx * half, j + dy * half, k + dz * half) >= need;
            }
        if (free) out[c] = kCellFree;
      }
  return out;
}

int EnvScenarios::obs_dim() const {
  switch (observation_) {
    case Observation::kThesis:
      return kThesisObsDim;
    case Observation::kSensing:
      return kSensingObsDim;
    case Observation::kLocal:
      return kLocalObsDim;
  }
  return 0;
}

EnvScenarios::EnvScenarios(std::vector<planner::Scenario> scenarios, const EnvOptions& options)
    : options_(options),
      dynamic_(options.collision == "dynamic"),
      tubes_(!dynamic_ || options.path_fraction > 0.0),
      observation_(options.observation == "thesis"    ? Observation::kThesis
                   : options.observation == "sensing" ? Observation::kSensing
                                                      : Observation::kLocal) {
  ValidateEnvOptions(options);
  if (scenarios.empty()) throw std::invalid_argument("scenario set: no scenarios given");
  std::map<const planner::VoxelMap*, std::shared_ptr<const VerticalClearance>> vertical_cache;
  std::map<std::pair<const void*, const void*>, std::shared_ptr<const std::vector<uint8_t>>>
      cells_cache;
  struct SharedTube {
    const planner::Path* path = nullptr;  // in a scenario this set keeps
    std::shared_ptr<const PathTube> tube;
  };
  std::map<uint64_t, SharedTube> tube_cache;
  struct SharedTrack {
    const planner::Path* path = nullptr;  // in a scenario this set keeps
    std::shared_ptr<const ArcTable> table;
  };
  std::map<uint64_t, SharedTrack> track_cache;
  scenarios_.reserve(scenarios.size());
  for (size_t i = 0; i < scenarios.size(); ++i) {
    auto src = std::make_shared<const planner::Scenario>(std::move(scenarios[i]));
    const planner::Scenario& sc = *src;
    const std::string name =
        sc.map_id + "/" + planner::ToString(sc.place) + "/" + std::to_string(i);
    auto fail = [&](const std::string& what) {
      throw std::invalid_argument("scenario " + std::to_string(i) + " (" + name + "): " + what);
    };
    if (!sc.map) fail("has no map");
    const planner::VoxelMap& map = *sc.map;
    if (!sc.clearance) fail("has no clearance field");
    const planner::ScalarField& cl = *sc.clearance;
    if (cl.nx != map.nx() || cl.ny != map.ny() || cl.nz != map.nz() ||
        static_cast<int64_t>(cl.values.size()) != map.cells()) {
      fail("clearance field is " + std::to_string(cl.nx) + "x" + std::to_string(cl.ny) + "x" +
           std::to_string(cl.nz) + " with " + std::to_string(cl.values.size()) +
           " values, the map is " + std::to_string(map.nx()) + "x" + std::to_string(map.ny()) +
           "x" + std::to_string(map.nz()));
    }
    if (sc.slave_path.size() < 2) {
      fail("slave_path has " + std::to_string(sc.slave_path.size()) + " points, needs >= 2");
    }
    if (static_cast<int>(sc.masters.size()) < std::max(1, options.masters)) {
      fail("has " + std::to_string(sc.masters.size()) +
           " master tracks, env.masters = " + std::to_string(options.masters));
    }
    const int masters = options.masters > 0 ? options.masters : static_cast<int>(sc.masters.size());
    if (masters > kMaxMasters) {
      fail("has " + std::to_string(masters) + " master tracks, at most " +
           std::to_string(kMaxMasters) + " are flown");
    }
    max_masters_ = std::max(max_masters_, masters);
    const double goal_gap = (sc.slave_path.back() - sc.goal).norm();
    if (goal_gap > options.goal_radius) {
      fail("goal " + Vec(sc.goal) + " is " + std::to_string(goal_gap) +
           " cells from the end of slave_path " + Vec(sc.slave_path.back()) +
           ", more than env.goal_radius");
    }

    PreparedScenario p;
    p.source = src;
    p.name = name;
    p.slave = ArcTable(sc.slave_path, /*horizontal=*/true, kTableSpacing);
    if (p.slave.length() < 1e-3) fail("slave_path has no horizontal length");
    std::vector<const planner::Path*> master_paths;
    for (int m = 0; m < masters; ++m) {
      const planner::MasterTrack& track = sc.masters[m];
      if (track.path.empty()) fail("master " + std::to_string(m) + " has an empty path");
      if (!(track.speed >= 0.0)) {
        fail("master " + std::to_string(m) + " speed is " + std::to_string(track.speed));
      }
      PreparedMaster pm;
      auto& shared = track_cache[HashMasters({&track.path}, 0, 0, 0)];
      if (!shared.table || *shared.path != track.path) {  // (a hash collision: its own table)
        shared = {&track.path, std::make_shared<const ArcTable>(track.path, /*horizontal=*/false, kTableSpacing)};
      }
      pm.track = shared.table;
      pm.speed = static_cast<float>(track.speed);
      const Meeting meeting = ClosestApproach(p.slave, *pm.track, options.speed);
      pm.meet = options.master_timing == "meet";
      pm.meet_arclength = static_cast<float>(meeting.master_s);
      pm.meet_step = static_cast<float>(meeting.slave_step);
      pm.start_offset = static_cast<float>(
          pm.meet ? meeting.master_s - track.speed * meeting.slave_step : track.start_offset);
      p.masters.push_back(std::move(pm));
      master_paths.push_back(&track.path);
    }
    auto& vertical = vertical_cache[sc.map.get()];
    if (!vertical) vertical = std::make_shared<const VerticalClearance>(map);
    p.vertical = vertical;
    if (tubes_) {
      std::vector<std::shared_ptr<const PathTube>> tubes;
      for (const planner::Path* path : master_paths) {
        auto& shared = tube_cache[HashMasters({path}, map.nx(), map.ny(), map.nz())];
        if (!shared.tube || *shared.path != *path) {  // (a hash collision: its own tube)
          // Its look-up within 1 cell beyond the separation: collisions and min_separation.
          shared = {path, std::make_shared<const PathTube>(*path, map.nx(), map.ny(), map.nz(),
                                                          static_cast<float>(options.master_separation) + 1.0f)};
        }
        tubes.push_back(shared.tube);
      }
      p.tube = std::make_shared<const MasterPathField>(std::move(tubes));
    }
    p.clearance = FieldView{cl.values.data(), cl.nx, cl.ny, cl.nz};
    p.occupancy = map.occupancy().data();
    auto& cells = cells_cache[{&cl, &map}];
    if (!cells) {
      cells = std::make_shared<const std::vector<uint8_t>>(BuildingCells(
          p.clearance, p.occupancy, static_cast<float>(options.building_radius)));
    }
    p.building_cells = cells;
    p.goal = sc.goal.cast<float>();
    p.extent = Eigen::Vector3f(float(map.nx()), float(map.ny()), float(map.nz()));
    p.d_gmax = static_cast<float>(map.Diagonal());
    p.max_steps = options.max_steps > 0
                      ? options.max_steps
                      : static_cast<int>(std::ceil(2.0 * p.slave.length() / options.speed)) + 20;
    scenarios_.push_back(std::move(p));
  }
}

std::shared_ptr<const EnvScenarios> MakeEnvScenarios(std::vector<planner::Scenario> scenarios,
                                                     const EnvOptions& options) {
  return std::make_shared<const EnvScenarios>(std::move(scenarios), options);
}

}  // namespace wingman::worker
