// The UAV avoidance environment of thesis section 6.2, one instance (EnvPool-style contract:
// Reset, Step(action), its own RNG seeded from seed + env id).
//
// Kinematics (eq. 6.2-6.4): the action picks a pitch angle theta in {-45, -25, 0, 25, 45} degrees;
// the slave moves at constant speed v: it advances v cos(theta) along the horizontal projection of
// its global path (arc length s) and climbs v sin(theta) relative to the path's height (offset h):
//     s' = min(s + v cos(theta), L),   h' = h + v sin(theta),   p' = path(s') + (0, 0, h').
// theta = 0 therefore flies the planned global path exactly; at the path's end (s = L) only the
// vertical motion remains.
//
// Reward (eq. 6.5-6.7): each step r_s = 1 - (d_g / d_gmax)^0.4 (d_g: distance to the goal after
// the step, d_gmax: map diagonal); the step that ends the episode gets r_goal (+150) at the goal
// or r_collision (-100) on a collision or leaving the map instead (eq. 6.7); a timeout step gets
// r_s and is truncated, not terminal.
//
// Endings, checked after each step in this order: out of the map (the box [-0.5, n - 0.5]^3),
// building (occupied cell or clearance < building_radius), master (distance < master_separation;
// dynamic mode: the closest approach during the step, both flying straight lines between their
// step positions; path mode: to the nearest point of a master path), goal (d_g < goal_radius),
// timeout (step count reaches max_steps).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "planner/random.h"
#include "worker/episode.h"
#include "worker/observation.h"
#include "worker/prepared_scenario.h"

namespace wingman::worker {

inline constexpr int kNumActions = 5;
inline constexpr std::array<float, kNumActions> kPitchDegrees = {-45.0f, -25.0f, 0.0f, 25.0f,
                                                                 45.0f};
inline constexpr int kActionLevel = 2;  // theta = 0
static_assert(kLocalObsDim == kLocalLookahead + kNumActions, "one look-ahead value per action");

struct StepResult {
  float reward = 0.0f;
  Outcome outcome = Outcome::kNone;  // kNone while the episode goes on
};

class UavEnv {
 public:
  // Throws std::invalid_argument if `scenarios` is null.
  UavEnv(std::shared_ptr<const EnvScenarios> scenarios, uint64_t seed, int env_id);

  int obs_dim() const { return obs_dim_; }
  int env_id() const { return env_id_; }
  const EnvScenarios& scenarios() const { return *set_; }

  // Starts an episode on the next scenario (drawn with this env's RNG, or the next of its cycle)
  // and writes the first observation to obs[0, obs_dim).
  void Reset(float* obs);
  // Starts an episode on scenario `index`; throws std::out_of_range for a bad index.
  void ResetTo(size_t index, float* obs);
  // Draw scenarios first, first + stride, ... (mod the set size) instead of at random.
  void SetScenarioCycle(size_t first, size_t stride);
  // The next episodes draw from `set` (same options; the current episode goes on in its own set).
  // Throws std::invalid_argument for a null set or other options.
  void SetScenarios(std::shared_ptr<const EnvScenarios> set);

  // One step; writes the next observation. Throws std::out_of_range for an action outside
  // [0, 5) and std::logic_error when called before Reset or after the episode ended.
  StepResult Step(int action, float* obs);

  // The episode that ended at the last Step (valid once it returned an outcome).
  const EpisodeRecord& last_episode() const { return record_; }
  EpisodeRecord TakeLastEpisode();

  // State, for baselines, views and tests.
  const PreparedScenario& scenario() const { return *sc_; }
  size_t scenario_index() const { return scenario_index_; }
  int step() const { return t_; }
  bool done() const { return done_; }
  float arclength() const { return s_; }
  float offset() const { return h_; }
  const Eigen::Vector3f& position() const { return pos_; }
  const Eigen::Vector3f& velocity() const { return vel_; }
  float episode_return() const { return return_; }
  float min_separation() const { return min_sep_; }
  planner::Rng& rng() { return rng_; }
  // The look-ahead's inputs besides the state: the masters as observed at this step, nearest
  // first (after the observed ones seen = false; local observation), and this episode's
  // collision rule (false: the static tube).
  std::span<const SeenMaster> observed_masters() const {
    return {sorted_.data(), static_cast<size_t>(num_masters())};
  }
  bool dynamic_rule() const { return dynamic_; }

  // The slave's position at arc length s and offset h on the current scenario.
  Eigen::Vector3f SlaveAt(float s, float h) const {
    Eigen::Vector3f p = sc_->slave.At(s);
    p.z() += h;
    return p;
  }
  // Distance from p to the nearest master at slave step `step` (dynamic) or to the nearest
  // master path (path mode), and the nearest master point.
  float Separation(const Eigen::Vector3f& p, int step, Eigen::Vector3f* nearest = nullptr) const;
  // Master m's true position at slave step `step` in this episode (its speed factor and timing
  // drawn at the reset: env.master_speed_scale, env.timing_jitter).
  Eigen::Vector3f MasterAt(size_t m, int step) const {
    return sc_->masters[m].track->At(offset_[m] + speed_[m] * static_cast<float>(step));
  }
  int num_masters() const { return static_cast<int>(sc_->masters.size()); }
  // True if p is outside the map or in a building (the first two endings).
  bool Blocked(const Eigen::Vector3f& p) const;
  // The ending (kNone if the flight goes on) of flying `action` from arc length s and offset h
  // at step t of this episode, with the same kinematics and checks as Step but without the
  // timeout and without changing the episode; the next state goes to *s_next, *h_next.
  // For searches over action sequences (worker/oracle.h).
  Outcome Transition(float s, float h, int t, int action, float* s_next, float* h_next) const;

 private:
  void Begin(size_t index, float* obs);
  void DrawMasterVariation();
  void WriteObs(const Eigen::Vector3f& master_point, const Eigen::Vector3f& master_vel,
                float* obs);
  // The masters as the sensor reports them at step t_ (local observation), nearest first.
  void ObserveMasters();
  // The local observation's per-action look-ahead (kNumActions values, worker/observation.h),
  // from the observed masters (sorted_) or the static tube.
  void WriteLookahead(float* out) const;
  void Record();

  std::shared_ptr<const EnvScenarios> set_;
  std::shared_ptr<const EnvScenarios> next_set_;  // taken at the next Reset
  const PreparedScenario* sc_ = nullptr;
  int env_id_;
  int obs_dim_;
  planner::Rng rng_;
  size_t cycle_next_ = 0, cycle_stride_ = 0;  // stride 0: random draws

  // Per-step constants from the options.
  std::array<float, kNumActions> dx_{}, dz_{};  // v cos(theta), v sin(theta)
  float goal_r2_, building_r_, sep_, exponent_, r_goal_, r_collision_;
  int record_every_;
  bool dynamic_;          // this episode's rule: moving masters (else the static tube)
  bool set_dynamic_;      // the scenario set's rule (env.collision)
  float path_fraction_;   // share of episodes under the static tube when set_dynamic_
  Observation observation_;
  ObsScales scales_{};
  float speed_lo_, speed_hi_, jitter_, noise_, miss_;
  float noise_max_;   // sensing_noise; noise_ is drawn from [0, noise_max_] per episode when noise_draw_
  bool noise_draw_;
  int delay_;

  // Episode state.
  size_t scenario_index_ = 0;
  int t_ = 0;
  bool done_ = true;
  float s_ = 0.0f, h_ = 0.0f;
  Eigen::Vector3f pos_ = Eigen::Vector3f::Zero(), vel_ = Eigen::Vector3f::Zero();
  float return_ = 0.0f, min_sep_ = 0.0f;
  std::vector<Eigen::Vector3f> master_pos_;  // [masters] at step t_
  std::vector<float> speed_, offset_;         // [masters] this episode's speed and start offset
  std::vector<SeenMaster> seen_, sorted_;     // [masters] observed at t_; nearest first
  EpisodeRecord record_;
};

}  // namespace wingman::worker
