#include "planner/scenario_generator.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "planner/path.h"
#include "planner/random.h"

namespace wingman::planner {
namespace {

uint64_t Fnv(const std::string& s, uint64_t h = 0xcbf29ce484222325ull) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

uint64_t Mix(uint64_t a, uint64_t b) { return DeriveSeed(a, b + 0x51ED27ull); }

// One map with its FM² planner (W cached) and the free cells of the flight band.
struct MapContext {
  std::string id;
  std::shared_ptr<const VoxelMap> map;
  std::unique_ptr<Fm2Planner> planner;
  std::vector<int64_t> band_cells;  // free, in the band, clearance >= endpoint_clearance
};

std::unique_ptr<MapContext> MakeContext(const std::string& spec, const ScenarioOptions& o) {
  auto ctx = std::make_unique<MapContext>();
  ctx->id = spec;
  MapOptions mo;
  mo.spec = spec;
  mo.city = o.city;
  ctx->map = std::make_shared<const VoxelMap>(LoadMap(mo));
  ctx->planner = std::make_unique<Fm2Planner>(o.fm2);
  const PlanSummary s = ctx->planner->SetMap(ctx->map);
  if (!s.ok()) throw ScenarioError("scenarios on '" + spec + "': " + s.message);
  const VoxelMap& m = *ctx->map;
  const ScalarField& c = *ctx->planner->clearance();
  const int k0 = std::max(0, static_cast<int>(std::ceil(o.band_min)));
  const int k1 = std::min(m.nz() - 1, static_cast<int>(std::floor(o.band_max)));
  for (int k = k0; k <= k1; ++k)
    for (int j = 0; j < m.ny(); ++j)
      for (int i = 0; i < m.nx(); ++i)
        if (!m.Occupied(i, j, k) && c.At(i, j, k) >= o.endpoint_clearance) ctx->band_cells.push_back(m.Index(i, j, k));
  if (ctx->band_cells.empty()) {
    throw ScenarioError("scenarios on '" + spec + "': no free cell with clearance >= " +
                        std::to_string(o.endpoint_clearance) + " in the flight band z in [" +
                        std::to_string(o.band_min) + ", " + std::to_string(o.band_max) + "]");
  }
  return ctx;
}

Eigen::Vector3d CellCentre(const VoxelMap& m, int64_t index) {
  const int i = static_cast<int>(index % m.nx());
  const int j = static_cast<int>((index / m.nx()) % m.ny());
  const int k = static_cast<int>(index / (static_cast<int64_t>(m.nx()) * m.ny()));
  return Eigen::Vector3d(i, j, k);
}

// A valid end point: the cell centre nearest p if it is free, in the band and clear enough,
// else the nearest such cell within `radius` cells (horizontally, same height first).
bool SnapEndPoint(const MapContext& ctx, const ScenarioOptions& o, const Eigen::Vector3d& p, int radius,
                  Eigen::Vector3d* out, int64_t* cell) {
  const VoxelMap& m = *ctx.map;
  const ScalarField& c = *ctx.planner->clearance();
  const int ci = static_cast<int>(std::lround(p.x())), cj = static_cast<int>(std::lround(p.y()));
  const int ck = static_cast<int>(std::lround(std::clamp(p.z(), o.band_min, o.band_max)));
  double best = 1e300;
  bool found = false;
  for (int dk = -1; dk <= 1; ++dk)
    for (int dj = -radius; dj <= radius; ++dj)
      for (int di = -radius; di <= radius; ++di) {
        const int i = ci + di, j = cj + dj, k = ck + dk;
        if (!m.InBounds(i, j, k) || k < o.band_min || k > o.band_max) continue;
        if (m.Occupied(i, j, k) || c.At(i, j, k) < o.endpoint_clearance) continue;
        const double d = di * di + dj * dj + 2.0 * dk * dk;
        if (d < best) {
          best = d;
          *out = Eigen::Vector3d(i, j, k);
          *cell = m.Index(i, j, k);
          found = true;
        }
      }
  return found;
}

Path Smoothed(const Path& raw, const ScalarField& clearance, const ScenarioOptions& o) {
  const SmoothResult r = SmoothPath(raw, clearance, o.smooth);
  return r.summary.ok() ? r.path : Resample(raw, o.point_spacing);
}

struct Setup {
  Path master;
  std::vector<double> master_s;
  Eigen::Vector3d conflict;
  Eigen::Vector3d goal;
  Eigen::Vector3d across;  // unit, horizontal: from C towards the starts' side
  double dist_cg = 0;
};

// Builds a setup (master path, conflict point, slave goal) and leaves T of its goal in the planner.
bool MakeSetup(MapContext& ctx, const ScenarioOptions& o, ConflictPlace place, Rng& rng, Setup* setup) {
  const VoxelMap& m = *ctx.map;
  const auto [lo, hi] = o.Range(place);
  const double f_mid = 0.5 * (lo + hi);
  Fm2Planner& pl = *ctx.planner;
  for (int attempt = 0; attempt < 50; ++attempt) {
    const Eigen::Vector3d a = CellCentre(m, ctx.band_cells[rng.Next() % ctx.band_cells.size()]);
    Eigen::Vector3d b;
    bool have_b = false;
    for (int t = 0; t < 100 && !have_b; ++t) {
      b = CellCentre(m, ctx.band_cells[rng.Next() % ctx.band_cells.size()]);
      have_b = (b - a).head<2>().norm() >= o.master_min_length;
    }
    if (!have_b) continue;
    const PlanResult mr = pl.Plan(a, b);
    if (!mr.summary.ok()) continue;
    Path master = Resample(Smoothed(mr.path, *pl.clearance(), o), o.point_spacing);
    if (!CollisionFree(m, master)) continue;
    const auto ms = ArcLengths(master);
    const double u = rng.Uniform(0.3, 0.7);
    const Eigen::Vector3d c = PointAt(master, ms, u * ms.back());
    const Eigen::Vector3d ahead = PointAt(master, ms, u * ms.back() + 2.0) - PointAt(master, ms, u * ms.back() - 2.0);
    Eigen::Vector2d tangent = ahead.head<2>();
    if (tangent.norm() < 1e-6) continue;
    tangent.normalize();
    Eigen::Vector2d normal(-tangent.y(), tangent.x());
    if (rng.Bernoulli(0.5)) normal = -normal;
    const double jitter = rng.Uniform(-0.6, 0.6);
    const Eigen::Vector2d dir(std::cos(jitter) * normal.x() - std::sin(jitter) * normal.y(),
                              std::sin(jitter) * normal.x() + std::cos(jitter) * normal.y());
    const double length = rng.Uniform(o.slave_min_length, o.slave_max_length);
    Eigen::Vector3d g_guess(c.x() + dir.x() * length * (1 - f_mid), c.y() + dir.y() * length * (1 - f_mid),
                            rng.Uniform(o.band_min, o.band_max));
    Eigen::Vector3d g;
    int64_t gcell;
    if (!SnapEndPoint(ctx, o, g_guess, 3, &g, &gcell)) continue;
    if ((g - c).head<2>().norm() < 3.0) continue;
    if (!pl.SetGoal(g).ok()) continue;
    setup->master = std::move(master);
    setup->master_s = ms;
    setup->conflict = c;
    setup->goal = g;
    Eigen::Vector3d across = c - g;
    across.z() = 0;
    setup->across = across.normalized();
    setup->dist_cg = (c - g).head<2>().norm();
    return true;
  }
  return false;
}

// Number of masters drawn from weights of 1, 2, 3, ... masters.
int DrawMasters(const std::vector<double>& weights, Rng& rng) {
  double total = 0;
  for (double w : weights) total += w;
  if (weights.empty() || !(total > 0)) return 1;
  double u = rng.Uniform() * total;
  for (size_t i = 0; i < weights.size(); ++i) {
    if ((u -= weights[i]) < 0) return static_cast<int>(i) + 1;
  }
  return static_cast<int>(weights.size());
}

// Adds masters to the scenarios of one setup (all of them share its goal and pass near its
// conflict point). Each extra master's smoothed FM² path crosses the scenario's slave path at
// another place than its conflicts (at least 0.12 of its arc length away), from any direction,
// with its end points at random heights of the band (so it may climb or descend). The masters fly
// towards a few end points around the setup, one FM² wave each, shared by all the setup's
// scenarios: a master to end point b that should cross the slave's path at P starts beyond P
// on the line from b and descends b's wave. The waves replace the planner's cached goal.
constexpr int kMasterEnds = 5;

void AddCrossingMasters(MapContext& ctx, const ScenarioOptions& o, const Setup& setup, Rng& rng,
                        const std::vector<int>& want, Scenario* scenarios, size_t count) {
  const VoxelMap& m = *ctx.map;
  Fm2Planner& pl = *ctx.planner;
  struct Pending {
    std::vector<double> arc;  // slave arc lengths
    std::vector<double> taken;  // fractions of its conflicts
  };
  std::vector<Pending> pending(count);
  bool any = false;
  for (size_t k = 0; k < count; ++k) {
    if (want[k] <= 1) continue;
    any = true;
    pending[k].arc = ArcLengths(scenarios[k].slave_path);
    for (const MasterTrack& t : scenarios[k].masters) {
      pending[k].taken.push_back(ClosestApproach(scenarios[k].slave_path, t.path).arclength_a / pending[k].arc.back());
    }
  }
  if (!any) return;
  for (int end = 0; end < kMasterEnds; ++end) {
    const double angle = rng.Uniform(0.0, 6.283185307179586);
    const double dist = rng.Uniform(15.0, 35.0);
    const Eigen::Vector3d guess(setup.conflict.x() + std::cos(angle) * dist, setup.conflict.y() + std::sin(angle) * dist,
                                rng.Uniform(o.band_min, o.band_max));
    Eigen::Vector3d b;
    int64_t cell;
    if (!SnapEndPoint(ctx, o, guess, 3, &b, &cell) || !pl.SetGoal(b).ok()) continue;
    for (size_t k = 0; k < count; ++k) {
      Scenario& sc = scenarios[k];
      Pending& p = pending[k];
      if (static_cast<int>(sc.masters.size()) >= want[k]) continue;
      const double len = p.arc.back();
      const auto far_from_taken = [&](double f) {
        for (double t : p.taken)
          if (std::abs(f - t) < 0.12) return false;
        return true;
      };
      for (int attempt = 0; attempt < 3; ++attempt) {
        const double f = rng.Uniform(0.15, 0.85);
        if (!far_from_taken(f)) continue;
        const Eigen::Vector3d c = PointAt(sc.slave_path, p.arc, f * len);
        Eigen::Vector2d away = (c - b).head<2>();
        if (away.norm() < 8.0 || away.norm() > 45.0) continue;
        away.normalize();
        const double beyond = rng.Uniform(10.0, 25.0);
        const Eigen::Vector3d ga(c.x() + away.x() * beyond, c.y() + away.y() * beyond, rng.Uniform(o.band_min, o.band_max));
        Eigen::Vector3d a;
        int64_t ca;
        if (!SnapEndPoint(ctx, o, ga, 3, &a, &ca)) continue;
        const PlanResult r = pl.Descend(a);
        if (!r.summary.ok()) continue;
        const Approach raw = ClosestApproach(sc.slave_path, r.path);
        if (raw.distance > o.conflict_distance + 1.5) continue;
        Path master = Resample(Smoothed(r.path, *pl.clearance(), o), o.point_spacing);
        if (!CollisionFree(m, master)) continue;
        const Approach ap = ClosestApproach(sc.slave_path, master);
        if (ap.distance > o.conflict_distance || !far_from_taken(ap.arclength_a / len)) continue;
        MasterTrack mt;
        mt.path = std::move(master);
        mt.speed = o.master_speed;
        mt.start_offset = ap.arclength_b - o.master_speed * (ap.arclength_a / o.slave_speed);
        sc.masters.push_back(std::move(mt));
        p.taken.push_back(ap.arclength_a / len);
        break;
      }
    }
  }
}

constexpr int kEmptyPasses = 5;  // passes over the given setups without a new start before giving up

// `only_setups` (may be null or empty: then setups 0, 1, 2, ... are drawn until `count` starts
// are found) restricts the setups to the given indices, visited in turn and again (a new start
// stream on every pass) until `count` starts are found; `setups_used` (may be null) receives the
// indices of the setups that gave at least one start, in order.

std::vector<Scenario> Generate(MapContext& ctx, ConflictPlace place, int count, const ScenarioOptions& o,
                               uint64_t seed, ScenarioSet set,
                               const std::function<ScenarioSet(const std::string&, int64_t)>& start_set,
                               const std::vector<uint64_t>* only_setups = nullptr,
                               std::vector<uint64_t>* setups_used = nullptr,
                               const std::vector<double>& masters_weights = {}) {
  std::vector<Scenario> out;
  if (count <= 0) return out;
  const VoxelMap& m = *ctx.map;
  Fm2Planner& pl = *ctx.planner;
  const auto [lo, hi] = o.Range(place);
  const uint64_t base = Mix(Mix(seed, Fnv(ctx.id)), static_cast<uint64_t>(place));
  const bool cycle = only_setups && !only_setups->empty();
  std::set<std::pair<int64_t, int64_t>> used;  // (start cell, goal cell)
  int failed_setups = 0;
  int made_in_pass = 0, empty_passes = 0;
  for (uint64_t visit = 0; static_cast<int>(out.size()) < count; ++visit) {
    const uint64_t pass = cycle ? visit / only_setups->size() : 0;
    const uint64_t setup_index = cycle ? (*only_setups)[visit % only_setups->size()] : visit;
    if (cycle && visit > 0 && visit % only_setups->size() == 0) {
      if (made_in_pass == 0 && ++empty_passes >= kEmptyPasses) {
        if (o.held_out_at_most) break;  // every start cell of the setups is used
        throw ScenarioError("scenarios on '" + ctx.id + "': only " + std::to_string(out.size()) + " of " +
                            std::to_string(count) + " " + ToString(place) + " starts found on the " +
                            std::to_string(only_setups->size()) +
                            " training setups (" + std::to_string(kEmptyPasses) +
                            " passes over them in a row found no new start; raise scenarios.train_per_place or lower "
                            "scenarios.held_out)");
      }
      if (made_in_pass > 0) empty_passes = 0;
      made_in_pass = 0;
    }
    Rng setup_rng(Mix(base, setup_index));
    Setup setup;
    if (!MakeSetup(ctx, o, place, setup_rng, &setup)) {
      if (cycle) {
        throw ScenarioError("scenarios on '" + ctx.id + "': training setup " + std::to_string(setup_index) +
                            " of " + ToString(place) + " could not be rebuilt");
      }
      if (++failed_setups > 20) {
        throw ScenarioError("scenarios on '" + ctx.id + "': could not build a master path and a slave goal for " +
                            ToString(place) + " after 20 setups");
      }
      continue;
    }
    const int64_t goal_cell = m.Index(static_cast<int>(setup.goal.x()), static_cast<int>(setup.goal.y()),
                                      static_cast<int>(setup.goal.z()));
    // Pass 0 is the stream every set has always drawn from; later passes draw new ones.
    const uint64_t stream = Mix(Mix(base, setup_index), 0x5E7 + static_cast<uint64_t>(set));
    Rng rng(pass == 0 ? stream : Mix(stream, 0xA55 + pass));
    const int want = std::min(o.starts_per_setup, count - static_cast<int>(out.size()));
    int made = 0;
    for (int attempt = 0; attempt < o.max_attempts && made < want; ++attempt) {
      const double f = rng.Uniform(lo, hi);
      const double ds = setup.dist_cg * f / (1.0 - f);
      const double jitter = rng.Uniform(-0.35, 0.35);
      const Eigen::Vector2d d(std::cos(jitter) * setup.across.x() - std::sin(jitter) * setup.across.y(),
                              std::sin(jitter) * setup.across.x() + std::cos(jitter) * setup.across.y());
      const Eigen::Vector3d guess(setup.conflict.x() + d.x() * ds, setup.conflict.y() + d.y() * ds,
                                  rng.Uniform(o.band_min, o.band_max));
      Eigen::Vector3d start;
      int64_t cell;
      if (!SnapEndPoint(ctx, o, guess, 2, &start, &cell)) continue;
      if (start_set(ctx.id, cell) != (set == ScenarioSet::kHeldOut ? ScenarioSet::kHeldOut : ScenarioSet::kTrain)) continue;
      if (used.count({cell, goal_cell})) continue;
      const double straight = (start - setup.goal).norm();
      if (straight < o.slave_min_length * 0.6) continue;
      const PlanResult r = pl.Descend(start);
      if (!r.summary.ok()) continue;
      // Cheap filter on the raw path before smoothing.
      const Approach raw_ap = ClosestApproach(r.path, setup.master);
      const double raw_len = Length(r.path);
      const double raw_f = raw_ap.arclength_a / raw_len;
      if (raw_ap.distance > o.conflict_distance + 1.5 || raw_f < lo - 0.08 || raw_f > hi + 0.08) continue;
      Path slave = Resample(Smoothed(r.path, *pl.clearance(), o), o.point_spacing);
      if (!CollisionFree(m, slave)) continue;
      const Approach ap = ClosestApproach(slave, setup.master);
      const double len = Length(slave);
      const double frac = ap.arclength_a / len;
      if (ap.distance > o.conflict_distance || frac < lo || frac > hi) continue;
      Scenario sc;
      sc.map = ctx.map;
      sc.clearance = pl.clearance();
      sc.map_id = ctx.id;
      sc.start = start;
      sc.goal = setup.goal;
      sc.slave_path = std::move(slave);
      sc.slave_raw_path = r.path;
      MasterTrack mt;
      mt.path = setup.master;
      mt.speed = o.master_speed;
      mt.start_offset = ap.arclength_b - o.master_speed * (ap.arclength_a / o.slave_speed);
      sc.masters.push_back(std::move(mt));
      sc.place = place;
      sc.conflict_point = ap.point_a;
      sc.conflict_arclength = ap.arclength_a;
      out.push_back(std::move(sc));
      used.insert({cell, goal_cell});
      ++made;
    }
    if (!masters_weights.empty() && made > 0) {  // after the setup's starts: the masters' waves replace its goal
      Rng masters_rng(Mix(stream, 0x3A57E5));
      std::vector<int> want(made);
      for (int& w : want) w = DrawMasters(masters_weights, masters_rng);
      AddCrossingMasters(ctx, o, setup, masters_rng, want, out.data() + (out.size() - made), made);
    }
    if (made > 0 && setups_used) setups_used->push_back(setup_index);
    made_in_pass += made;
    if (cycle) continue;  // (the passes are counted above)
    // Twenty setups in a row without a start mean the place cannot be filled here; failures
    // spread over a long set (1000 held-out starts need dozens of setups) do not.
    if (made > 0) {
      failed_setups = 0;
    } else if (++failed_setups > 20) {
      throw ScenarioError("scenarios on '" + ctx.id + "': could not place " + ToString(place) +
                          " conflicts (20 setups in a row without a single accepted start)");
    }
  }
  return out;
}

ScenarioSet StartSetOf(uint64_t seed, const std::string& map_id, int64_t cell) {
  // One cell in four is held out.
  return (Mix(Mix(seed, Fnv(map_id)), static_cast<uint64_t>(cell) + 0xCE11) & 3) == 0 ? ScenarioSet::kHeldOut
                                                                                      : ScenarioSet::kTrain;
}

}  // namespace

bool ScenarioOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  for (const auto& p : places) {
    if (!ParseConflictPlace(p, nullptr)) return fail("scenarios.places: unknown place '" + p + "'");
  }
  for (const auto* r : {&near_start, &middle, &near_goal}) {
    if (r->size() != 2 || !((*r)[0] < (*r)[1]) || (*r)[0] <= 0.0 || (*r)[1] >= 1.0) {
      return fail("conflict fraction ranges must be [lo, hi] with 0 < lo < hi < 1");
    }
  }
  if (!(band_min <= band_max)) return fail("band_min must be <= band_max");
  if (!(slave_min_length <= slave_max_length)) return fail("slave_min_length must be <= slave_max_length");
  if (train_maps.empty()) return fail("train_maps must name at least one map");
  for (const auto& spec : train_maps) {
    uint64_t city_seed;
    if (CitySeedOf(spec, &city_seed) && city_seed >= kReservedCitySeeds) {
      return fail("train_maps: '" + spec + "': city seeds >= " + std::to_string(kReservedCitySeeds) +
                  " are reserved for validation and test maps");
    }
  }
  double weights = 0;
  for (double w : masters_weights) weights += w;
  if (masters_weights.empty() || !(weights > 0)) return fail("masters_weights must have a positive weight");
  std::string sub;
  if (!fm2.IsValid(&sub)) return fail("fm2: " + sub);
  if (!smooth.IsValid(&sub)) return fail("smooth: " + sub);
  return true;
}

ScenarioOptions ScenarioOptions::Small() {
  ScenarioOptions o;
  o.mode = "library";
  o.train_per_place = 3;
  o.held_out = 6;
  o.held_out_map_per_place = 1;
  o.held_out_maps = {"city:seed=1001"};
  o.starts_per_setup = 3;
  return o;
}

std::pair<double, double> ScenarioOptions::Range(ConflictPlace place) const {
  const std::vector<double>& r = place == ConflictPlace::kNearStart ? near_start
                                 : place == ConflictPlace::kMiddle  ? middle
                                                                    : near_goal;
  return {r[0], r[1]};
}

ScenarioLibrary::ScenarioLibrary(const ScenarioOptions& options, uint64_t seed) : options_(options), seed_(seed) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("invalid scenario options: " + why);
}

ScenarioSet ScenarioLibrary::StartSet(const std::string& map_id, int64_t cell) const {
  return StartSetOf(seed_, map_id, cell);
}

const std::vector<Scenario>& ScenarioLibrary::Get(ScenarioSet set) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int s = static_cast<int>(set);
  const int t = static_cast<int>(ScenarioSet::kTrain);
  if (set == ScenarioSet::kHeldOut && !have_[t]) {  // the held-out starts need the training setups
    sets_[t] = Generate(ScenarioSet::kTrain);
    have_[t] = true;
  }
  if (!have_[s]) {
    sets_[s] = Generate(set);
    have_[s] = true;
  }
  return sets_[s];
}

const std::vector<Scenario>& ScenarioLibrary::Train() { return Get(ScenarioSet::kTrain); }
const std::vector<Scenario>& ScenarioLibrary::HeldOut() { return Get(ScenarioSet::kHeldOut); }
const std::vector<Scenario>& ScenarioLibrary::HeldOutMaps() { return Get(ScenarioSet::kHeldOutMaps); }
const std::vector<Scenario>& ScenarioLibrary::Validation() { return Get(ScenarioSet::kValidation); }

bool CitySeedOf(const std::string& spec, uint64_t* seed) {
  if (spec.rfind("city:", 0) != 0) return false;
  const auto at = spec.find("seed=");
  if (at == std::string::npos) {
    *seed = 1;  // the city spec's default
    return true;
  }
  *seed = std::strtoull(spec.c_str() + at + 5, nullptr, 10);
  return true;
}

std::string StreamCitySpec(uint64_t seed, uint64_t stream, uint64_t index) {
  const uint64_t city = 1 + DeriveSeed(Mix(seed, 0x57EA + stream), index) % (kReservedCitySeeds - 1);
  return "city:seed=" + std::to_string(city) + ",style=mixed";
}

std::string TestCitySpec(int i) { return "city:seed=" + std::to_string(3000001 + i) + ",style=mixed"; }

std::vector<Scenario> ScenarioLibrary::Generate(ScenarioSet set) {
  const ScenarioOptions& o = options_;
  std::vector<ConflictPlace> places;
  for (const auto& p : o.places) {
    ConflictPlace cp;
    ParseConflictPlace(p, &cp);
    places.push_back(cp);
  }
  std::vector<Scenario> out;
  const auto& maps = set == ScenarioSet::kHeldOutMaps  ? o.held_out_maps
                     : set == ScenarioSet::kValidation ? o.validation_maps
                                                       : o.train_maps;
  const auto start_set = [this](const std::string& id, int64_t cell) { return StartSet(id, cell); };
  const int slots = static_cast<int>(maps.size() * places.size());
  if (set == ScenarioSet::kTrain) train_setups_.assign(slots, {});
  int slot = 0;
  for (const auto& spec : maps) {
    auto ctx = MakeContext(spec, o);
    for (ConflictPlace place : places) {
      int count = o.train_per_place;
      if (set == ScenarioSet::kHeldOutMaps) count = o.held_out_map_per_place;
      if (set == ScenarioSet::kValidation) count = o.validation_per_place;
      if (set == ScenarioSet::kHeldOut) count = o.held_out / slots + (slot < o.held_out % slots ? 1 : 0);
      // Held-out starts fly the training setups (same masters and goals, other start cells).
      const std::vector<uint64_t>* only = set == ScenarioSet::kHeldOut ? &train_setups_[slot] : nullptr;
      std::vector<uint64_t>* record = set == ScenarioSet::kTrain ? &train_setups_[slot] : nullptr;
      const std::vector<double> no_extra;
      auto part = planner::Generate(*ctx, place, count, o, seed_, set, start_set, only, record,
                                    set == ScenarioSet::kValidation ? o.masters_weights : no_extra);
      ++slot;
      for (auto& s : part) out.push_back(std::move(s));
    }
  }
  return out;
}

std::vector<Scenario> GenerateScenarios(const std::string& map_spec, ConflictPlace place, int count,
                                        const ScenarioOptions& options, uint64_t seed, ScenarioSet set,
                                        const std::vector<double>& masters_weights) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("invalid scenario options: " + why);
  auto ctx = MakeContext(map_spec, options);
  const auto start_set = [seed](const std::string& id, int64_t cell) { return StartSetOf(seed, id, cell); };
  return Generate(*ctx, place, count, options, seed, set, start_set, nullptr, nullptr, masters_weights);
}

}  // namespace wingman::planner
