#include "planner/fm2.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "planner/edt.h"

namespace wingman::planner {
namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string Fmt(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z());
  return buf;
}

}  // namespace

bool Fm2Options::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(saturation > 0.0)) return fail("saturation must be > 0");
  if (!(min_velocity > 0.0 && min_velocity <= 1.0)) return fail("min_velocity must be in (0, 1]");
  if (!(step > 0.0)) return fail("step must be > 0");
  if (first_wave != "edt" && first_wave != "fmm") return fail("first_wave must be edt or fmm");
  return marching.IsValid(why);
}

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSuccess: return "success";
    case PlanStatus::kInvalidOptions: return "invalid-options";
    case PlanStatus::kNoMap: return "no-map";
    case PlanStatus::kStartOutsideMap: return "start-outside-map";
    case PlanStatus::kStartInObstacle: return "start-in-obstacle";
    case PlanStatus::kGoalOutsideMap: return "goal-outside-map";
    case PlanStatus::kGoalInObstacle: return "goal-in-obstacle";
    case PlanStatus::kUnreachable: return "unreachable";
    case PlanStatus::kDeadlineExceeded: return "deadline-exceeded";
    case PlanStatus::kDescentFailed: return "descent-failed";
  }
  return "unknown";
}

Fm2Planner::Fm2Planner(Fm2Options options) : options_(std::move(options)) {}

PlanSummary Fm2Planner::SetMap(std::shared_ptr<const VoxelMap> map) {
  const auto t0 = Clock::now();
  PlanSummary s;
  has_goal_ = false;
  map_.reset();
  std::string why;
  if (!options_.IsValid(&why)) {
    s.status = PlanStatus::kInvalidOptions;
    s.message = "invalid FM² options: " + why;
    return s;
  }
  if (!map || map->cells() == 0) {
    s.status = PlanStatus::kNoMap;
    s.message = "no map";
    return s;
  }
  const int nx = map->nx(), ny = map->ny(), nz = map->nz();
  // The clearance of the previous map is refilled in place (no 25 MB allocation and page faults
  // per map on a 280x280x80 grid) unless someone else still holds it.
  std::shared_ptr<ScalarField> clearance = std::move(clearance_store_);
  clearance_.reset();
  if (!clearance || clearance.use_count() > 1) clearance = std::make_shared<ScalarField>();
  clearance->nx = nx;
  clearance->ny = ny;
  clearance->nz = nz;
  const float sat = static_cast<float>(options_.saturation);
  const float inv_sat = 1.0f / sat;
  const float vmin = static_cast<float>(options_.min_velocity);
  velocity_.resize(static_cast<size_t>(map->cells()));
  const uint8_t* occ = map->occupancy().data();
  float* w = velocity_.data();
  const size_t n = velocity_.size();
  if (options_.first_wave == "edt") {
    // SetSpeed below rewrites every cell of an equal-sized marcher: no reset needed.
    if (marcher_.nx() != nx || marcher_.ny() != ny || marcher_.nz() != nz) marcher_.Resize(nx, ny, nz);
    SquaredEdt3d(occ, nx, ny, nz, &clearance->values, &edt_work_);
    // D = sqrt(D²) (ClearanceEdt's values) and W = min(D, s) / s in one pass.
    float* d = clearance->values.data();
    for (size_t c = 0; c < n; ++c) {
      const float r = std::sqrt(d[c]);
      const float dc = r > 1e30f ? kNoObstacleClearance : r;
      d[c] = dc;
      w[c] = occ[c] ? 0.0f : std::max(std::min(dc, sat) * inv_sat, vmin);
    }
  } else {
    // The first wave as a marching front from every obstacle cell at unit speed.
    marcher_.Resize(nx, ny, nz);
    std::vector<FmSource> sources;
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          if (map->Occupied(i, j, k)) sources.push_back({i, j, k, 0.0f});
    if (sources.empty()) {
      clearance->values.assign(static_cast<size_t>(map->cells()), kNoObstacleClearance);
    } else {
      FastMarchingOptions first = options_.marching;
      first.deadline_ms = 0.0;
      marcher_.Run(sources, first);
      marcher_.ExportTimes(&clearance->values);
    }
    const float* d = clearance->values.data();
    for (size_t c = 0; c < n; ++c) w[c] = occ[c] ? 0.0f : std::max(std::min(d[c], sat) * inv_sat, vmin);
  }
  marcher_.SetSpeed(w);
  map_ = std::move(map);
  clearance_store_ = clearance;
  clearance_ = std::move(clearance);
  s.status = PlanStatus::kSuccess;
  s.cells = map_->cells();
  s.velocity_ms = MsSince(t0);
  s.message = "velocity map ready";
  return s;
}

PlanStatus Fm2Planner::CheckPoint(const Eigen::Vector3d& p, bool is_start, std::string* message) const {
  const char* what = is_start ? "start" : "goal";
  if (!p.allFinite() || !map_->Contains(p)) {
    *message = std::string(what) + " " + Fmt(p) + " is outside the map";
    return is_start ? PlanStatus::kStartOutsideMap : PlanStatus::kGoalOutsideMap;
  }
  if (map_->OccupiedAt(p)) {
    *message = std::string(what) + " " + Fmt(p) + " is inside an obstacle";
    return is_start ? PlanStatus::kStartInObstacle : PlanStatus::kGoalInObstacle;
  }
  return PlanStatus::kSuccess;
}

PlanSummary Fm2Planner::SetGoal(const Eigen::Vector3d& goal) { return RunSecondWave(goal, nullptr); }

PlanSummary Fm2Planner::RunSecondWave(const Eigen::Vector3d& goal, const Eigen::Vector3d* start) {
  PlanSummary s;
  if (!map_) {
    s.status = PlanStatus::kNoMap;
    s.message = "no map (call SetMap first)";
    return s;
  }
  s.cells = map_->cells();
  if (has_goal_ && goal == goal_) {
    if (!start) marcher_.Resume();  // SetGoal promises the whole field
    s = goal_summary_;
    s.arrival_ms = 0.0;
    return s;
  }
  has_goal_ = false;
  s.status = CheckPoint(goal, false, &s.message);
  if (!s.ok()) return s;
  const auto t0 = Clock::now();
  const int i = static_cast<int>(std::lround(goal.x()));
  const int j = static_cast<int>(std::lround(goal.y()));
  const int k = static_cast<int>(std::lround(goal.z()));
  const float w = velocity_[map_->Index(i, j, k)];
  const float t = static_cast<float>((goal - Eigen::Vector3d(i, j, k)).norm() / w);
  // The descent's first steps read T within two cells of the start (the interpolation's corners
  // and their neighbours): the wave pauses once those are frozen.
  std::vector<int32_t> stop;
  if (start) {
    const int si = static_cast<int>(std::lround(start->x())), sj = static_cast<int>(std::lround(start->y())),
              sk = static_cast<int>(std::lround(start->z()));
    for (int dk = -2; dk <= 2; ++dk)
      for (int dj = -2; dj <= 2; ++dj)
        for (int di = -2; di <= 2; ++di)
          if (map_->InBounds(si + di, sj + dj, sk + dk)) stop.push_back(marcher_.PaddedIndex(si + di, sj + dj, sk + dk));
  }
  const FmSummary fm = marcher_.Run({{i, j, k, t}}, options_.marching, std::move(stop));
  s.arrival_ms = MsSince(t0);
  if (fm.status == FmStatus::kDeadlineExceeded) {
    s.status = PlanStatus::kDeadlineExceeded;
    s.message = "second wave: " + fm.message;
    return s;
  }
  if (!fm.ok()) {
    s.status = PlanStatus::kInvalidOptions;
    s.message = "second wave: " + fm.message;
    return s;
  }
  s.status = PlanStatus::kSuccess;
  s.message = "arrival time ready";
  goal_ = goal;
  has_goal_ = true;
  goal_summary_ = s;
  return s;
}

double Fm2Planner::ArrivalInterpolated(const Eigen::Vector3d& p) const {
  const int i0 = static_cast<int>(std::floor(p.x())), j0 = static_cast<int>(std::floor(p.y())),
            k0 = static_cast<int>(std::floor(p.z()));
  const double fx = p.x() - i0, fy = p.y() - j0, fz = p.z() - k0;
  double sum = 0.0, wsum = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int i = i0 + (c & 1), j = j0 + ((c >> 1) & 1), k = k0 + ((c >> 2) & 1);
    if (!map_->InBounds(i, j, k)) continue;
    const float t = Arrival(i, j, k);
    if (t == kUnreached) continue;
    const double w = ((c & 1) ? fx : 1 - fx) * (((c >> 1) & 1) ? fy : 1 - fy) * (((c >> 2) & 1) ? fz : 1 - fz);
    sum += w * t;
    wsum += w;
  }
  return wsum > 1e-12 ? sum / wsum : static_cast<double>(kUnreached);
}

Eigen::Vector3d Fm2Planner::CellGradient(int i, int j, int k) const {
  const float t = Arrival(i, j, k);
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  const int d[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int a = 0; a < 3; ++a) {
    const float lo = Arrival(i - d[a][0], j - d[a][1], k - d[a][2]);
    const float hi = Arrival(i + d[a][0], j + d[a][1], k + d[a][2]);
    const bool has_lo = lo != kUnreached, has_hi = hi != kUnreached;
    if (has_lo && has_hi) g[a] = 0.5 * (static_cast<double>(hi) - lo);
    else if (has_hi) g[a] = static_cast<double>(hi) - t;
    else if (has_lo) g[a] = static_cast<double>(t) - lo;
  }
  return g;
}

bool Fm2Planner::Direction(const Eigen::Vector3d& p, Eigen::Vector3d* dir) const {
  const int i0 = static_cast<int>(std::floor(p.x())), j0 = static_cast<int>(std::floor(p.y())),
            k0 = static_cast<int>(std::floor(p.z()));
  const double fx = p.x() - i0, fy = p.y() - j0, fz = p.z() - k0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int c = 0; c < 8; ++c) {
    const int i = i0 + (c & 1), j = j0 + ((c >> 1) & 1), k = k0 + ((c >> 2) & 1);
    if (!map_->InBounds(i, j, k) || Arrival(i, j, k) == kUnreached) continue;
    Eigen::Vector3d g = CellGradient(i, j, k);
    const double n = g.norm();
    if (n < 1e-12) continue;
    const double w = ((c & 1) ? fx : 1 - fx) * (((c >> 1) & 1) ? fy : 1 - fy) * (((c >> 2) & 1) ? fz : 1 - fz);
    sum += (w / n) * g;
  }
  const double n = sum.norm();
  if (n < 1e-9) return false;
  *dir = -sum / n;
  return true;
}

PlanResult Fm2Planner::Descend(const Eigen::Vector3d& start) {
  PlanResult r;
  PlanSummary& s = r.summary;
  if (!map_) {
    s.status = PlanStatus::kNoMap;
    s.message = "no map (call SetMap first)";
    return r;
  }
  s.cells = map_->cells();
  if (!has_goal_) {
    s.status = PlanStatus::kInvalidOptions;
    s.message = "no goal (call SetGoal first)";
    return r;
  }
  s.status = CheckPoint(start, true, &s.message);
  if (!s.ok()) return r;
  const auto t0 = Clock::now();
  const int si = static_cast<int>(std::lround(start.x())), sj = static_cast<int>(std::lround(start.y())),
            sk = static_cast<int>(std::lround(start.z()));
  const float tstart = Arrival(si, sj, sk);
  if (tstart == kUnreached) {
    s.status = PlanStatus::kUnreachable;
    s.message = "the goal " + Fmt(goal_) + " cannot be reached from the start " + Fmt(start);
    s.path_ms = MsSince(t0);
    return r;
  }
  const double step = options_.step;
  // The path is at most T(start) * max W = T(start) long; allow generous slack.
  const int64_t max_steps = static_cast<int64_t>(4.0 * (tstart + 4.0) / step) + 1000;
  Eigen::Vector3d x = start;
  r.path.push_back(x);
  double best = ArrivalInterpolated(x);
  int stalled = 0;
  for (int64_t n = 0; n < max_steps; ++n) {
    if ((x - goal_).norm() <= step) {
      if ((x - goal_).norm() > 1e-9) r.path.push_back(goal_);
      s.status = PlanStatus::kSuccess;
      s.message = "success";
      s.path_ms = MsSince(t0);
      return r;
    }
    Eigen::Vector3d dir;
    bool have = Direction(x, &dir);
    if (!have || stalled > 8) {
      // Discrete fallback: jump to the reached 26-neighbour cell of least arrival time.
      const int ci = static_cast<int>(std::lround(x.x())), cj = static_cast<int>(std::lround(x.y())),
                ck = static_cast<int>(std::lround(x.z()));
      float tbest = Arrival(ci, cj, ck);
      Eigen::Vector3d target(ci, cj, ck);
      bool found = false;
      for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            if (!map_->InBounds(ci + di, cj + dj, ck + dk)) continue;
            const float t = Arrival(ci + di, cj + dj, ck + dk);
            if (t < tbest) {
              tbest = t;
              target = Eigen::Vector3d(ci + di, cj + dj, ck + dk);
              found = true;
            }
          }
      if (!found) {
        s.status = PlanStatus::kDescentFailed;
        s.message = "gradient descent stalled at " + Fmt(x);
        s.path_ms = MsSince(t0);
        return r;
      }
      x = target;
      stalled = 0;
      best = ArrivalInterpolated(x);
      r.path.push_back(x);
      continue;
    }
    x += step * dir;
    // Stay on the grid of cell centres (the descent direction can point out at the border).
    x = x.cwiseMax(Eigen::Vector3d::Zero()).cwiseMin(Eigen::Vector3d(map_->nx() - 1, map_->ny() - 1, map_->nz() - 1));
    r.path.push_back(x);
    const double t = ArrivalInterpolated(x);
    if (t < best - 1e-6) {
      best = t;
      stalled = 0;
    } else {
      ++stalled;
    }
  }
  s.status = PlanStatus::kDescentFailed;
  s.message = "gradient descent did not reach the goal in " + std::to_string(max_steps) + " steps";
  s.path_ms = MsSince(t0);
  return r;
}

PlanResult Fm2Planner::Plan(const Eigen::Vector3d& start, const Eigen::Vector3d& goal) {
  PlanResult r;
  if (!map_) {
    r.summary.status = PlanStatus::kNoMap;
    r.summary.message = "no map (call SetMap first)";
    return r;
  }
  // Check the start before paying for a second wave.
  std::string msg;
  const PlanStatus st = CheckPoint(start, true, &msg);
  if (st != PlanStatus::kSuccess) {
    r.summary.status = st;
    r.summary.message = msg;
    r.summary.cells = map_->cells();
    return r;
  }
  const PlanSummary g = RunSecondWave(goal, options_.stop_at_start ? &start : nullptr);
  if (!g.ok()) {
    r.summary = g;
    return r;
  }
  r = Descend(start);
  r.summary.arrival_ms = g.arrival_ms;
  return r;
}

}  // namespace wingman::planner
