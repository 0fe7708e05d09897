#include "worker/uav_env.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace wingman::worker {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kDegToRad = 3.14159265358979323846f / 180.0f;

// Smallest squared distance between two points flying straight lines during one step:
// their offset goes linearly from a (start) to a + b (end).
inline float SweptDistance2(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float bb = b.squaredNorm();
  const float tau = bb > 0.0f ? std::clamp(-a.dot(b) / bb, 0.0f, 1.0f) : 0.0f;
  return (a + tau * b).squaredNorm();
}

inline bool OutsideMap(const PreparedScenario& sc, const Eigen::Vector3f& p) {
  return !(p.x() >= -0.5f && p.y() >= -0.5f && p.z() >= -0.5f && p.x() <= sc.extent.x() - 0.5f &&
           p.y() <= sc.extent.y() - 0.5f && p.z() <= sc.extent.z() - 0.5f);
}

// Inside an occupied cell, or closer than `radius` (env.building_radius) to a building
// (interpolated clearance). The cell table (BuildingCells) answers without the interpolation
// away from buildings.
inline bool InBuilding(const PreparedScenario& sc, const Eigen::Vector3f& p, float radius) {
  const FieldView& f = sc.clearance;
  const Eigen::Vector3i c = CellOf(p, f.nx, f.ny, f.nz);
  const uint8_t cell = (*sc.building_cells)[f.Index(c.x(), c.y(), c.z())];
  return cell != kCellFree && (cell == kCellOccupied || f.Interpolate(p) < radius);
}

}  // namespace

namespace {
constexpr std::array<const char*, kNumOutcomes> kOutcomeNameTable = {
    "none", "goal", "collision_building", "collision_master", "out_of_map", "timeout"};
static_assert(static_cast<int>(Outcome::kTimeout) == kNumOutcomes - 1);
}  // namespace

const char* ToString(Outcome outcome) {
  const auto k = static_cast<size_t>(outcome);
  return k < kOutcomeNameTable.size() ? kOutcomeNameTable[k] : "unknown";
}

std::span<const char* const> OutcomeNames() { return kOutcomeNameTable; }

uint64_t OutcomeCounts::episodes() const {
  uint64_t total = 0;
  for (int i = 1; i < kNumOutcomes; ++i) total += n[i];
  return total;
}

EpisodeSummaryMessage ToMessage(const EpisodeRecord& record, const std::string& run_id,
                                uint32_t worker_id, uint64_t policy_version, uint64_t env_steps) {
  EpisodeSummaryMessage m;
  m.run_id = run_id;
  m.worker_id = worker_id;
  m.policy_version = policy_version;
  m.env_steps = env_steps;
  m.scenario = record.scenario;
  m.outcome = ToString(record.outcome);
  m.episode_return = record.episode_return;
  m.length = record.length;
  m.min_separation = record.min_separation;
  m.path = record.path;
  return m;
}

UavEnv::UavEnv(std::shared_ptr<const EnvScenarios> scenarios, uint64_t seed, int env_id)
    : set_(std::move(scenarios)), env_id_(env_id), obs_dim_(0), rng_(0) {
  if (!set_) throw std::invalid_argument("UavEnv: no scenario set given");
  const EnvOptions& o = set_->options();
  rng_ = planner::Rng(planner::DeriveSeed(seed, static_cast<uint64_t>(env_id)));
  obs_dim_ = set_->obs_dim();
  for (int a = 0; a < kNumActions; ++a) {
    const double theta = kPitchDegrees[a] * kDegToRad;
    dx_[a] = static_cast<float>(o.speed * std::cos(theta));
    dz_[a] = static_cast<float>(o.speed * std::sin(theta));
  }
  dz_[kActionLevel] = 0.0f;  // exactly level
  goal_r2_ = static_cast<float>(o.goal_radius * o.goal_radius);
  building_r_ = static_cast<float>(o.building_radius);
  sep_ = static_cast<float>(o.master_separation);
  exponent_ = static_cast<float>(o.reward_exponent);
  r_goal_ = static_cast<float>(o.reward_goal);
  r_collision_ = static_cast<float>(o.reward_collision);
  record_every_ = o.path_record_every;
  dynamic_ = set_dynamic_ = set_->dynamic();
  path_fraction_ = set_dynamic_ && set_->has_tubes() ? static_cast<float>(o.path_fraction) : 0.0f;
  observation_ = set_->observation();
  scales_.inv_range = static_cast<float>(1.0 / o.sensing_range);
  scales_.inv_2v = static_cast<float>(1.0 / (2.0 * o.speed));
  speed_lo_ = static_cast<float>(o.master_speed_scale[0]);
  speed_hi_ = static_cast<float>(o.master_speed_scale[1]);
  jitter_ = static_cast<float>(o.timing_jitter);
  noise_ = noise_max_ = static_cast<float>(o.sensing_noise);
  noise_draw_ = o.sensing_noise_draw && o.sensing_noise > 0.0;
  miss_ = static_cast<float>(o.sensing_miss);
  delay_ = o.sensing_delay;
  const size_t masters = static_cast<size_t>(std::max(1, set_->max_masters()));
  master_pos_.resize(masters);
  speed_.resize(masters);
  offset_.resize(masters);
  seen_.resize(masters);
  sorted_.resize(masters);
}

void UavEnv::SetScenarioCycle(size_t first, size_t stride) {
  cycle_next_ = first % set_->size();
  cycle_stride_ = stride;
}

void UavEnv::SetScenarios(std::shared_ptr<const EnvScenarios> set) {
  if (!set) throw std::invalid_argument("UavEnv::SetScenarios: no scenario set given");
  if (set->obs_dim() != obs_dim_ || set->dynamic() != set_dynamic_ ||
      (path_fraction_ > 0.0f && !set->has_tubes())) {
    throw std::invalid_argument("UavEnv::SetScenarios: the new set has other environment options");
  }
  next_set_ = std::move(set);
}

void UavEnv::Reset(float* obs) {
  if (next_set_) {
    set_ = std::move(next_set_);
    next_set_ = nullptr;
    const size_t masters = static_cast<size_t>(std::max(1, set_->max_masters()));
    if (masters > master_pos_.size()) {
      master_pos_.resize(masters);
      speed_.resize(masters);
      offset_.resize(masters);
      seen_.resize(masters);
      sorted_.resize(masters);
    }
    if (cycle_stride_ > 0) cycle_next_ %= set_->size();
  }
  size_t index;
  if (cycle_stride_ > 0) {
    index = cycle_next_;
    cycle_next_ = (cycle_next_ + cycle_stride_) % set_->size();
  } else {
    index = static_cast<size_t>(rng_.Int(0, static_cast<int>(set_->size()) - 1));
  }
  Begin(index, obs);
}

void UavEnv::ResetTo(size_t index, float* obs) {
  if (index >= set_->size()) {
    throw std::out_of_range("UavEnv::ResetTo: scenario " + std::to_string(index) +
                            " not in a set of " + std::to_string(set_->size()));
  }
  Begin(index, obs);
}

void UavEnv::Begin(size_t index, float* obs) {
  sc_ = &(*set_)[index];
  const PreparedScenario& sc = *sc_;
  scenario_index_ = index;
  t_ = 0;
  s_ = 0.0f;
  h_ = 0.0f;
  pos_ = SlaveAt(0.0f, 0.0f);
  vel_ = SlaveAt(dx_[kActionLevel], 0.0f) - pos_;  // as if the last step had been level
  return_ = 0.0f;
  done_ = false;

  if (path_fraction_ > 0.0f) dynamic_ = !rng_.Bernoulli(path_fraction_);
  DrawMasterVariation();
  if (noise_draw_) noise_ = static_cast<float>(rng_.Uniform(0.0, noise_max_));
  Eigen::Vector3f master_point = Eigen::Vector3f::Zero(), master_vel = Eigen::Vector3f::Zero();
  for (size_t m = 0; m < sc.masters.size(); ++m) master_pos_[m] = MasterAt(m, 0);
  min_sep_ = Separation(pos_, 0, &master_point);
  if (dynamic_) {
    for (size_t m = 0; m < sc.masters.size(); ++m) {
      if (master_pos_[m] == master_point) {
        master_vel = master_pos_[m] - MasterAt(m, -1);
        break;
      }
    }
  }
  for (SeenMaster& seen : seen_) seen.seen = false;

  record_.outcome = Outcome::kNone;
  record_.scenario_index = index;
  record_.scenario = sc.name;
  record_.place = sc.source->place;
  record_.source = sc.source;
  record_.path.clear();
  record_.path.reserve(3 * (static_cast<size_t>(sc.max_steps) / record_every_ + 2));
  Record();
  WriteObs(master_point, master_vel, obs);
}

void UavEnv::DrawMasterVariation() {
  const PreparedScenario& sc = *sc_;
  const bool vary = dynamic_ && (speed_lo_ != 1.0f || speed_hi_ != 1.0f || jitter_ > 0.0f);
  for (size_t m = 0; m < sc.masters.size(); ++m) {
    const PreparedMaster& pm = sc.masters[m];
    if (!vary) {  // no draw: the RNG stream stays that of the nominal environment
      speed_[m] = pm.speed;
      offset_[m] = pm.start_offset;
      continue;
    }
    const float k = speed_lo_ == speed_hi_ ? speed_lo_ : static_cast<float>(rng_.Uniform(speed_lo_, speed_hi_));
    const float late = jitter_ > 0.0f ? static_cast<float>(rng_.Uniform(-jitter_, jitter_)) : 0.0f;
    speed_[m] = k * pm.speed;
    offset_[m] = pm.OffsetFor(k, late);
  }
}

void UavEnv::ObserveMasters() {
  const PreparedScenario& sc = *sc_;
  const size_t nm = sc.masters.size();
  for (size_t m = 0; m < nm; ++m) {
    SeenMaster& seen = seen_[m];
    const bool was_seen = seen.seen;
    const Eigen::Vector3f before = seen.point;
    if (miss_ > 0.0f && rng_.Bernoulli(miss_)) {
      seen.seen = false;
      continue;
    }
    Eigen::Vector3f q = MasterAt(m, t_ - delay_);
    if (noise_ > 0.0f) {
      q += noise_ * Eigen::Vector3f(static_cast<float>(rng_.Normal()), static_cast<float>(rng_.Normal()),
                                    static_cast<float>(rng_.Normal()));
    }
    seen.point = q;
    seen.vel = was_seen ? Eigen::Vector3f(q - before)
                        : Eigen::Vector3f(MasterAt(m, t_ - delay_) - MasterAt(m, t_ - delay_ - 1));
    seen.seen = true;
  }
  // Nearest first (insertion sort: at most kMaxMasters).
  size_t n = 0;
  for (size_t m = 0; m < nm; ++m) {
    if (!seen_[m].seen) continue;
    const float d = (seen_[m].point - pos_).squaredNorm();
    size_t i = n++;
    while (i > 0 && (sorted_[i - 1].point - pos_).squaredNorm() > d) {
      sorted_[i] = sorted_[i - 1];
      --i;
    }
    sorted_[i] = seen_[m];
  }
  for (size_t m = n; m < nm; ++m) sorted_[m].seen = false;
}

float UavEnv::Separation(const Eigen::Vector3f& p, int step, Eigen::Vector3f* nearest) const {
  const PreparedScenario& sc = *sc_;
  if (!dynamic_) {
    const MasterPathField::Nearest n = sc.tube->Query(p);
    if (nearest) *nearest = n.point;
    return n.distance;
  }
  float best = kInf;
  for (size_t m = 0; m < sc.masters.size(); ++m) {
    const Eigen::Vector3f q = MasterAt(m, step);
    const float d2 = (p - q).squaredNorm();
    if (d2 < best) {
      best = d2;
      if (nearest) *nearest = q;
    }
  }
  return std::sqrt(best);
}

bool UavEnv::Blocked(const Eigen::Vector3f& p) const {
  return OutsideMap(*sc_, p) || InBuilding(*sc_, p, building_r_);
}

StepResult UavEnv::Step(int action, float* obs) {
  if (static_cast<unsigned>(action) >= static_cast<unsigned>(kNumActions)) {
    throw std::out_of_range("UavEnv::Step: action " + std::to_string(action) + " is not in [0, " +
                            std::to_string(kNumActions) + ")");
  }
  if (done_) throw std::logic_error("UavEnv::Step: the episode has ended (or not begun); Reset");
  const PreparedScenario& sc = *sc_;
  const Eigen::Vector3f prev = pos_;
  s_ = std::min(s_ + dx_[action], sc.slave.length());  // eq. 6.3 along the path's projection
  h_ += dz_[action];                                   // eq. 6.4
  ++t_;
  pos_ = SlaveAt(s_, h_);
  vel_ = pos_ - prev;

  // Separation from the masters: dynamic = closest approach during the step.
  float sep;
  Eigen::Vector3f master_point, master_vel = Eigen::Vector3f::Zero();
  if (dynamic_) {
    float swept2 = kInf, end2 = kInf;
    const size_t nm = sc.masters.size();
    for (size_t m = 0; m < nm; ++m) {
      const Eigen::Vector3f before = master_pos_[m];
      const Eigen::Vector3f now = MasterAt(m, t_);
      master_pos_[m] = now;
      const Eigen::Vector3f a = prev - before;
      swept2 = std::min(swept2, SweptDistance2(a, (pos_ - now) - a));
      const float d2 = (pos_ - now).squaredNorm();
      if (d2 < end2) {
        end2 = d2;
        master_point = now;
        master_vel = now - before;
      }
    }
    sep = std::sqrt(swept2);
  } else {
    const MasterPathField::Nearest n = sc.tube->Query(pos_);
    sep = n.distance;
    master_point = n.point;
  }
  min_sep_ = std::min(min_sep_, sep);

  // Endings, in the documented order.
  const float dg2 = (sc.goal - pos_).squaredNorm();
  Outcome outcome = Outcome::kNone;
  if (OutsideMap(sc, pos_)) {
    outcome = Outcome::kOutOfMap;
  } else if (InBuilding(sc, pos_, building_r_)) {
    outcome = Outcome::kCollisionBuilding;
  } else if (sep < sep_) {
    outcome = Outcome::kCollisionMaster;
  } else if (dg2 < goal_r2_) {
    outcome = Outcome::kGoal;
  } else if (t_ >= sc.max_steps) {
    outcome = Outcome::kTimeout;
  }

  // Reward (eq. 6.6-6.7).
  float reward;
  if (outcome == Outcome::kGoal) {
    reward = r_goal_;
  } else if (outcome != Outcome::kNone && outcome != Outcome::kTimeout) {
    reward = r_collision_;
  } else {
    reward = 1.0f - std::pow(std::sqrt(dg2) / sc.d_gmax, exponent_);
  }
  return_ += reward;

  WriteObs(master_point, master_vel, obs);
  if (outcome != Outcome::kNone) {
    done_ = true;
    Record();
    record_.outcome = outcome;
    record_.episode_return = return_;
    record_.length = static_cast<uint32_t>(t_);
    record_.min_separation = min_sep_;
  } else if (t_ % record_every_ == 0) {
    Record();
  }
  return {reward, outcome};
}

Outcome UavEnv::Transition(float s, float h, int t, int action, float* s_next,
                          float* h_next) const {
  const PreparedScenario& sc = *sc_;
  const Eigen::Vector3f prev = SlaveAt(s, h);
  *s_next = std::min(s + dx_[action], sc.slave.length());
  *h_next = h + dz_[action];
  const Eigen::Vector3f pos = SlaveAt(*s_next, *h_next);
  if (OutsideMap(sc, pos)) return Outcome::kOutOfMap;
  if (InBuilding(sc, pos, building_r_)) return Outcome::kCollisionBuilding;
  float sep2;
  if (dynamic_) {
    sep2 = kInf;
    for (size_t m = 0; m < sc.masters.size(); ++m) {
      const Eigen::Vector3f before = MasterAt(m, t);
      const Eigen::Vector3f a = prev - before;
      sep2 = std::min(sep2, SweptDistance2(a, (pos - MasterAt(m, t + 1)) - a));
    }
  } else {
    const float d = sc.tube->Query(pos).distance;
    sep2 = d * d;
  }
  if (std::sqrt(sep2) < sep_) return Outcome::kCollisionMaster;
  if ((sc.goal - pos).squaredNorm() < goal_r2_) return Outcome::kGoal;
  return Outcome::kNone;
}

void UavEnv::WriteObs(const Eigen::Vector3f& master_point, const Eigen::Vector3f& master_vel,
                      float* obs) {
  const ObsInputs in{pos_, vel_, master_point, master_vel, s_, h_};
  switch (observation_) {
    case Observation::kThesis:
      WriteThesisObs(*sc_, pos_, obs);
      return;
    case Observation::kSensing:
      WriteSensingObs(*sc_, scales_, in, obs);
      return;
    case Observation::kLocal:
      if (dynamic_) {
        ObserveMasters();
        WriteLocalObs(*sc_, scales_, in, sorted_.data(), num_masters(), false, obs);
      } else {  // the static tube: its nearest points to p and to the point ahead, standing still
        Eigen::Vector3f ahead = sc_->slave.At(s_ + kAheadCells);
        ahead.z() += h_;
        const SeenMaster tube[2] = {{master_point, Eigen::Vector3f::Zero(), true},
                                    {sc_->tube->Query(ahead).point, Eigen::Vector3f::Zero(), true}};
        WriteLocalObs(*sc_, scales_, in, tube, 2, true, obs);
      }
      WriteLookahead(obs + kLocalLookahead);
      return;
  }
}

void UavEnv::WriteLookahead(float* out) const {
  const PreparedScenario& sc = *sc_;
  const float length = sc.slave.length();
  const float sep2 = sep_ * sep_;
  // The observed masters that can come within master_separation during the horizon: in t steps
  // the slave moves at most speed * (cos + sin) t <= 1.42 speed t, a master |v_m| t.
  std::array<const SeenMaster*, kMaxMasters> near{};
  int num_near = 0;
  if (dynamic_) {
    for (int m = 0; m < num_masters() && num_near < kMaxMasters; ++m) {
      const SeenMaster& o = sorted_[m];
      if (!o.seen) break;
      const float reach = sep_ + (1.42f * dx_[kActionLevel] + o.vel.norm()) * kLookaheadSteps;
      if ((o.point - pos_).squaredNorm() < reach * reach) near[num_near++] = &o;
    }
  }
  // The path points of the steps, looked up once for the actions of equal dx (+-25 and +-45
  // degrees fly the same arc lengths): path[owner][t - 1] for the first ready[owner] steps.
  std::array<std::array<Eigen::Vector3f, kLookaheadSteps>, kNumActions> path;
  std::array<int, kNumActions> ready{};
  for (int a = 0; a < kNumActions; ++a) {
    int owner = 0;
    while (dx_[owner] != dx_[a]) ++owner;
    std::array<Eigen::Vector3f, kLookaheadSteps>& points = path[owner];
    float s = s_, h = h_;
    Eigen::Vector3f prev = pos_;
    int free = kLookaheadSteps;
    for (int t = 1; t <= kLookaheadSteps; ++t) {
      s = std::min(s + dx_[a], length);
      h += dz_[a];
      if (ready[owner] < t) {  // the steps come in order: ready[owner] == t - 1
        points[t - 1] = sc.slave.At(s);
        ready[owner] = t;
      }
      Eigen::Vector3f p = points[t - 1];  // SlaveAt(s, h)
      p.z() += h;
      bool conflict = Blocked(p);
      if (!conflict && dynamic_) {
        // Each observed master flies on at its observed velocity; the check is the ending's
        // swept distance over the step.
        for (int m = 0; m < num_near && !conflict; ++m) {
          const SeenMaster& o = *near[m];
          const Eigen::Vector3f before = o.point + o.vel * static_cast<float>(t - 1);
          const Eigen::Vector3f d = prev - before;
          conflict = SweptDistance2(d, (p - (before + o.vel)) - d) < sep2;
        }
      } else if (!conflict) {
        conflict = sc.tube->Within(p, sep_);
      }
      if (conflict) {
        free = t - 1;
        break;
      }
      if ((sc.goal - p).squaredNorm() < goal_r2_) break;  // the goal comes first
      prev = p;
    }
    out[a] = static_cast<float>(free) * (1.0f / kLookaheadSteps);
  }
}

void UavEnv::Record() {
  record_.path.push_back(pos_.x());
  record_.path.push_back(pos_.y());
  record_.path.push_back(pos_.z());
}

EpisodeRecord UavEnv::TakeLastEpisode() {
  EpisodeRecord out = std::move(record_);
  record_ = EpisodeRecord{};
  return out;
}

}  // namespace wingman::worker
