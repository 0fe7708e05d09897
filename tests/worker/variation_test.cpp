// The local observation against hand-computed values, and the per-episode variation of the
// masters and the imperfect sensing against their distributions (worker/uav_env.h,
// worker/observation.h), on the fixture scenarios (tests/worker/fixtures.h).
#include <gtest/gtest.h>

#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <time.h>

#include "tests/worker/fixtures.h"
#include "worker/env_batch.h"
#include "worker/scenario_feed.h"
#include "worker/uav_env.h"

namespace wingman::worker {
namespace {

using testing::BaseScenario;
using testing::Crossing;
using testing::FarAway;
using testing::FixtureOptions;

constexpr float kTol = 1e-5f;

std::shared_ptr<const EnvScenarios> Set(std::vector<planner::MasterTrack> masters, const EnvOptions& o,
                                        FixtureOptions f = {}) {
  planner::Scenario s = BaseScenario(f);
  s.masters = std::move(masters);
  std::vector<planner::Scenario> v;
  v.push_back(std::move(s));
  return MakeEnvScenarios(std::move(v), o);
}

TEST(LocalObservation, ValuesAtResetAndAfterThreeSteps) {
  FixtureOptions f;
  f.box_lo = {{0, 5, 0}};
  f.box_hi = {{4, 7, 1}};  // a low roof (top face z = 1.5) under the start (2, 6, 3)
  EnvOptions o;            // local, dynamic, meet timing
  ASSERT_EQ(o.observation, "local");
  UavEnv env(Set({Crossing()}, o, f), 1, 0);
  ASSERT_EQ(env.obs_dim(), kLocalObsDim);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  // Goal (17, 6, 3) from (2, 6, 3): (15, 0, 0) / 64, shorter than 1: kept.
  EXPECT_NEAR(obs[0], 15 / 64.0, kTol);
  EXPECT_NEAR(obs[1], 0, kTol);
  EXPECT_NEAR(obs[2], 0, kTol);
  EXPECT_NEAR(obs[3], 0, kTol);
  // Meet timing: the master reaches (10, 6, 3) at step 8, so at step 0 it is at arc length -2,
  // waiting at (10, 0, 3): relative (8, -6, 0) / 10, norm 1; it stands still (v_m = 0).
  EXPECT_NEAR(obs[4], 0.8, 1e-4);
  EXPECT_NEAR(obs[5], -0.6, 1e-4);
  EXPECT_NEAR(obs[6], 0, kTol);
  EXPECT_NEAR(obs[7], -0.5, kTol);  // (v_m - v_s) / 2v = (0 - 1) / 2
  EXPECT_NEAR(obs[8], 0, kTol);
  EXPECT_NEAR(obs[9], 0, kTol);
  EXPECT_EQ(obs[10], 1.0f);  // seen
  for (int i = 11; i < 18; ++i) EXPECT_EQ(obs[i], 0.0f) << i;  // no second master
  EXPECT_NEAR(obs[18], (9.5 - 3) / 10, kTol);   // up to the map's top face
  EXPECT_NEAR(obs[19], (3 - 1.5) / 10, kTol);   // down to the roof
  EXPECT_NEAR(obs[20], (9.5 - 3) / 10, kTol);   // 4 cells ahead, (6, 6, 3): the top
  EXPECT_NEAR(obs[21], 0.35, kTol);             // past the roof: down to the ground face -0.5
  EXPECT_NEAR(obs[22], 3.5 / 40, kTol);
  EXPECT_NEAR(obs[23], 0, kTol);
  EXPECT_NEAR(obs[24], 15 / 64.0, kTol);
  EXPECT_NEAR(obs[25], 0, kTol);
  for (int i = 30; i < 37; ++i) EXPECT_EQ(obs[i], 0.0f) << i;  // no third master
  // Closest approach, r = (8, -6, 0), w = v_m - v_s = (-1, 0, 0): t* = -r.w / |w|^2 = 8 steps,
  // miss r + 8 w = (0, -6, 0).
  EXPECT_NEAR(obs[37], 10 / 32.0, kTol);
  EXPECT_NEAR(obs[38], 8 / 16.0, kTol);
  EXPECT_NEAR(obs[39], 6 / 10.0, kTol);
  EXPECT_NEAR(obs[40], 0, kTol);
  for (int m = 1; m < 3; ++m) {  // unseen masters read far, late, wide
    EXPECT_EQ(obs[37 + 4 * m], 1.0f);
    EXPECT_EQ(obs[38 + 4 * m], 1.0f);
    EXPECT_EQ(obs[39 + 4 * m], 1.0f);
    EXPECT_EQ(obs[40 + 4 * m], 0.0f);
  }
  // Three level steps: slave (5, 6, 3); master at arc length 1 -> (10, 1, 3), moving +y.
  for (int i = 0; i < 3; ++i) env.Step(kActionLevel, obs.data());
  EXPECT_NEAR(obs[4], 0.5, 1e-4);
  EXPECT_NEAR(obs[5], -0.5, 1e-4);
  EXPECT_NEAR(obs[7], -0.5, kTol);
  EXPECT_NEAR(obs[8], 0.5, kTol);
  EXPECT_NEAR(obs[23], 3 / 15.0, kTol);
  EXPECT_NEAR(obs[24], 12 / 64.0, kTol);
  // r = (5, -5, 0), w = (-1, 1, 0): t* = 10 / 2 = 5 steps, miss 0 (a collision course).
  EXPECT_NEAR(obs[37], std::sqrt(50.0) / 32, kTol);
  EXPECT_NEAR(obs[38], 5 / 16.0, kTol);
  EXPECT_NEAR(obs[39], 0, 1e-4);
  EXPECT_NEAR(obs[40], 0, 1e-4);
  env.Step(4, obs.data());  // climb 45 degrees: h = sin(45)
  EXPECT_NEAR(obs[25], std::sin(M_PI / 4) / 8, kTol);
  for (float v : obs) {
    EXPECT_GE(v, -1.0f);
    EXPECT_LE(v, 1.0f);
  }
}

TEST(LocalObservation, TheNearestOfTwoMastersComesFirst) {
  EnvOptions o;
  o.master_timing = "scenario";  // the fixtures' offsets: far (0, 0, 9), crossing (10, 0, 3)
  UavEnv env(Set({FarAway(), Crossing()}, o), 1, 0);
  std::vector<float> obs(env.obs_dim());
  env.ResetTo(0, obs.data());
  EXPECT_EQ(obs[10], 1.0f);
  EXPECT_EQ(obs[17], 1.0f);
  // The far master (-2, -6, 6) (norm 8.7) is nearer than the crossing one (8, -6, 0) (norm 10).
  const Eigen::Vector3f far = Eigen::Vector3f(-2, -6, 6) / 10.0f;
  EXPECT_NEAR(obs[4], far.x(), 1e-4);
  EXPECT_NEAR(obs[6], far.z(), 1e-4);
  EXPECT_NEAR(obs[11], 0.8, 1e-4);
  EXPECT_NEAR(obs[12], -0.6, 1e-4);
}

// The master's speed factor k keeps the meeting: at the meeting step the master is at the
// meeting point for every k; a step earlier it is k cells before it.
TEST(MasterVariation, EverySpeedFactorStillMeetsTheSlaveFlownStraight) {
  for (double k : {0.5, 1.0, 2.0}) {
    EnvOptions o;
    o.master_speed_scale = {k, k};
    UavEnv env(Set({Crossing()}, o), 1, 0);
    std::vector<float> obs(env.obs_dim());
    env.ResetTo(0, obs.data());
    EXPECT_NEAR((env.MasterAt(0, 8) - Eigen::Vector3f(10, 6, 3)).norm(), 0.0f, 1e-3f) << k;
    EXPECT_NEAR((env.MasterAt(0, 7) - Eigen::Vector3f(10, 6 - k, 3)).norm(), 0.0f, 1e-3f) << k;
  }
}

// Timing jitter J: the arrival at the meeting point is late by a uniform draw in [-J, J] steps:
// mean 0, variance J^2 / 3, never outside.
TEST(MasterVariation, TimingJitterIsUniform) {
  EnvOptions o;
  o.timing_jitter = 6.0;
  // A long crossing master (y from -10 to 21), so that no arrival is clamped at a path end.
  UavEnv env(Set({testing::Master({10, -10, 3}, {10, 21, 3}, 1.0, 0.0)}, o), 7, 0);
  std::vector<float> obs(env.obs_dim());
  const int n = 4000;
  double sum = 0, sum2 = 0, lo = 1e9, hi = -1e9;
  for (int i = 0; i < n; ++i) {
    env.ResetTo(0, obs.data());
    // Master speed 1 along +y: its y at step 8 is 6 - late.
    const double late = 6.0 - env.MasterAt(0, 8).y();
    sum += late;
    sum2 += late * late;
    lo = std::min(lo, late);
    hi = std::max(hi, late);
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 4 * std::sqrt(12.0 / n));  // 4 standard errors
  EXPECT_NEAR(var, 12.0, 0.1 * 12.0);
  EXPECT_GE(lo, -6.0 - 1e-4);
  EXPECT_LE(hi, 6.0 + 1e-4);
  EXPECT_LT(lo, -5.5);
  EXPECT_GT(hi, 5.5);
}

// Sensing noise sigma: each observed coordinate is the truth plus N(0, sigma^2).
TEST(ImperfectSensing, PositionNoiseHasItsStandardDeviation) {
  EnvOptions o;
  o.sensing_noise = 1.0;
  o.sensing_range = 100.0;  // no rescaling of the relative position
  UavEnv env(Set({Crossing()}, o), 3, 0);
  std::vector<float> obs(env.obs_dim());
  const int n = 5000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    env.ResetTo(0, obs.data());
    const double dx = obs[4] * 100.0 - 8.0;  // true relative x: 8
    sum += dx;
    sum2 += dx * dx;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(sd, 1.0, 0.05);
}

// Drawn noise: sigma ~ U[0, s] per episode, so the error e has E[e^2] = E[sigma^2] = s^2 / 3
// and E[e^4] = 3 E[sigma^4] = 3 s^4 / 5 (a fixed sigma = s would give s^2 and 3 s^4).
TEST(ImperfectSensing, DrawnNoiseHasTheMomentsOfAUniformStandardDeviation) {
  EnvOptions o;
  o.sensing_noise = 2.0;
  o.sensing_noise_draw = true;
  o.sensing_range = 100.0;
  UavEnv env(Set({Crossing()}, o), 3, 0);
  std::vector<float> obs(env.obs_dim());
  const int n = 20000;
  double m2 = 0, m4 = 0;
  for (int i = 0; i < n; ++i) {
    env.ResetTo(0, obs.data());
    const double dx = obs[4] * 100.0 - 8.0;
    m2 += dx * dx;
    m4 += dx * dx * dx * dx;
  }
  m2 /= n;
  m4 /= n;
  // sd of the mean of e^2: sqrt((E e^4 - (E e^2)^2) / n) = sqrt((9.6 - 1.78) / n), about 0.02.
  EXPECT_NEAR(m2, 4.0 / 3.0, 0.1);
  EXPECT_NEAR(m4 / (m2 * m2), (3.0 * 16.0 / 5.0) / (16.0 / 9.0), 0.6);  // kurtosis 5.4, not 3
}

TEST(MixedRules, EachEpisodeDrawsItsRuleAndTheObservationSaysWhich) {
  // A master that has long finished its path across the slave's line hovers at (10, 11, 3),
  // 5 cells from the slave's level flight: harmless as a moving master, a collision under the
  // static tube, whose axis x = 10 the slave crosses at step 8.
  EnvOptions o;  // local, dynamic
  o.master_timing = "scenario";
  const planner::MasterTrack done = testing::Master({10, 0, 3}, {10, 11, 3}, 1.0, 100.0);
  for (double fraction : {0.0, 0.3, 1.0}) {
    o.path_fraction = fraction;
    UavEnv env(Set({done}, o), 5, 0);
    std::vector<float> obs(env.obs_dim());
    const int n = 1000;
    int tube = 0;
    for (int i = 0; i < n; ++i) {
      env.ResetTo(0, obs.data());
      const bool flagged = obs[kLocalRule] == 1.0f;
      ASSERT_TRUE(flagged || obs[kLocalRule] == 0.0f);
      if (flagged) {
        // Slave (2, 6, 3), the point ahead (6, 6, 3): both nearest tube points are (10, 6, 3).
        EXPECT_NEAR(obs[4], 0.8, 1e-4);
        EXPECT_NEAR(obs[5], 0.0, 1e-4);
        EXPECT_NEAR(obs[11], 0.8, 1e-4);
        EXPECT_EQ(obs[17], 1.0f);
        EXPECT_NEAR(obs[7], -0.5, kTol);  // the tube stands still: v_m - v_s = -v_s
      } else {
        EXPECT_NEAR(obs[4], 0.8, 1e-4);  // (8, 5, 0) / 10 has norm 0.943: kept
        EXPECT_NEAR(obs[5], 0.5, 1e-4);
        EXPECT_EQ(obs[17], 0.0f);  // one master
      }
      StepResult r;
      for (int k = 0; k < 100 && r.outcome == Outcome::kNone; ++k) r = env.Step(kActionLevel, obs.data());
      EXPECT_EQ(r.outcome, flagged ? Outcome::kCollisionMaster : Outcome::kGoal) << "episode " << i;
      tube += flagged;
    }
    // Binomial(1000, fraction): sd at most 0.016; 5 sd.
    EXPECT_NEAR(tube / double(n), fraction, 0.08) << "path_fraction " << fraction;
  }
}

TEST(MixedRules, TrainingSetsTheFractionOnlyForTheDynamicRule) {
  TrainingVariation v;
  v.path_fraction = 0.25;
  EnvOptions dynamic;
  EXPECT_EQ(v.Apply(dynamic).path_fraction, 0.25);
  EnvOptions path;
  path.collision = "path";
  EXPECT_EQ(v.Apply(path).path_fraction, 0.0);
  EXPECT_EQ(TrainingVariation::None().Apply(dynamic).path_fraction, 0.0);
  // A set prepared without tubes cannot be handed to an env that draws the tube.
  dynamic.path_fraction = 0.25;
  UavEnv env(Set({Crossing()}, dynamic), 1, 0);
  EnvOptions none;
  EXPECT_THROW(env.SetScenarios(Set({Crossing()}, none)), std::invalid_argument);
}

TEST(ImperfectSensing, MissedMastersAreZerosAtTheirRate) {
  EnvOptions o;
  o.sensing_miss = 0.1;
  UavEnv env(Set({Crossing()}, o), 5, 0);
  std::vector<float> obs(env.obs_dim());
  const int n = 5000;
  int missed = 0;
  for (int i = 0; i < n; ++i) {
    env.ResetTo(0, obs.data());
    if (obs[10] == 0.0f) {
      ++missed;
      for (int k = 4; k < 11; ++k) ASSERT_EQ(obs[k], 0.0f);
    }
  }
  const double sd = std::sqrt(0.1 * 0.9 / n);
  EXPECT_NEAR(missed / double(n), 0.1, 4 * sd);
}

TEST(ImperfectSensing, ADelayShowsThePreviousStep) {
  EnvOptions now, late;
  late.sensing_delay = 1;
  UavEnv a(Set({Crossing()}, now), 1, 0), b(Set({Crossing()}, late), 1, 0);
  std::vector<float> oa(a.obs_dim()), ob(b.obs_dim()), prev(a.obs_dim());
  a.ResetTo(0, oa.data());
  b.ResetTo(0, ob.data());
  for (int t = 1; t <= 5; ++t) {
    prev = oa;
    a.Step(kActionLevel, oa.data());
    b.Step(kActionLevel, ob.data());
    // b's master relative position is a's true one of the step before, seen from b's slave now:
    // the slave moved +1 in x, so the relative x is one less.
    EXPECT_NEAR(ob[4] * 10, prev[4] * 10 - 1.0f, 1e-3) << t;
    EXPECT_NEAR(ob[5], prev[5], 1e-4) << t;
  }
}

// A feed of two fake cities: window k holds cities max(0, k - 1) .. k; a batch moves to window
// k + 1 every refresh_steps env steps, deterministically.
TEST(ScenarioFeed, WindowsHoldTheNewestCitiesAndBatchesMoveOnAtTheirSteps) {
  EnvOptions o;
  auto plan = [](uint64_t k) {
    std::vector<planner::Scenario> city;
    for (int i = 0; i <= static_cast<int>(k % 3); ++i) {
      planner::Scenario s = BaseScenario();
      s.masters = {Crossing()};
      s.map_id = "city-" + std::to_string(k);
      city.push_back(std::move(s));
    }
    return city;
  };
  auto feed = std::make_shared<ScenarioFeed>(plan, o, 2, 64);
  EXPECT_EQ(feed->Window(0)->size(), 1u);
  EXPECT_EQ(feed->Window(1)->size(), 1u + 2u);
  EXPECT_EQ(feed->Window(2)->size(), 2u + 3u);
  EXPECT_EQ((*feed->Window(2))[0].source->map_id, "city-1");
  auto replay = std::make_shared<ScenarioFeed>(plan, o, 2, 64);
  EnvBatch batch(replay, 4, 1);
  batch.Reset();
  std::vector<int32_t> actions(4, kActionLevel);
  for (int t = 0; t < 16; ++t) batch.Step(actions);  // 64 env steps
  EXPECT_EQ(batch.window(), 1u);
  for (int t = 0; t < 16; ++t) batch.Step(actions);
  EXPECT_EQ(batch.window(), 2u);
  EXPECT_GE(replay->stats().cities, 3u);
}

// The planning thread's CPU is counted apart from its wall time: a city that takes 20 ms of CPU
// and sleeps 50 ms counts at least the 20 ms in plan_cpu_s, and the sleep only in plan_s.
TEST(ScenarioFeed, CountsThePlanningThreadsCpuApartFromItsWallTime) {
  auto thread_cpu = [] {
    timespec t{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  };
  auto plan = [thread_cpu](uint64_t k) {  // by value: the planning thread may outlive the test
    const double until = thread_cpu() + 0.02;
    volatile double x = 0;
    while (thread_cpu() < until) x = x + 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    planner::Scenario s = BaseScenario();
    s.masters = {Crossing()};
    s.map_id = "city-" + std::to_string(k);
    return std::vector<planner::Scenario>{s};
  };
  auto feed = std::make_shared<ScenarioFeed>(plan, EnvOptions{}, 1, 8);
  ASSERT_TRUE(feed->Window(2));  // cities 0 (in the constructor), 1 and 2 (the planning thread)
  const FeedStats s = feed->stats();
  ASSERT_GE(s.cities, 3u);
  EXPECT_GE(s.plan_cpu_s, 0.02 * 3);
  EXPECT_GE(s.plan_s, s.plan_cpu_s + 0.05 * 3);
}

// stream_wait = false: a batch whose next window is not planned yet keeps flying its own and
// counts the refresh as skipped; once the planner is let go, the next refresh moves on.
TEST(ScenarioFeed, WithoutWaitingABatchKeepsItsWindowUntilTheNextIsPlanned) {
  EnvOptions o;
  // The planner may go on after the test ends (it is not joined): what it uses is its own.
  struct Gate {
    std::mutex m;
    std::condition_variable cv;
    bool go = false;
  };
  auto gate = std::make_shared<Gate>();
  auto plan = [gate](uint64_t k) {
    if (k >= 1) {
      std::unique_lock<std::mutex> lock(gate->m);
      gate->cv.wait(lock, [&] { return gate->go; });
    }
    planner::Scenario s = BaseScenario();
    s.masters = {Crossing()};
    s.map_id = "city-" + std::to_string(k);
    return std::vector<planner::Scenario>{s};
  };
  auto feed = std::make_shared<ScenarioFeed>(plan, o, 1, 8, /*wait=*/false);
  EnvBatch batch(feed, 4, 1);
  batch.Reset();
  std::vector<int32_t> actions(4, kActionLevel);
  batch.Step(actions);
  batch.Step(actions);  // 8 env steps: a refresh point, nothing planned beyond window 0
  EXPECT_EQ(batch.window(), 0u);
  EXPECT_EQ(feed->stats().skipped, 1u);
  {
    std::lock_guard<std::mutex> lock(gate->m);
    gate->go = true;
  }
  gate->cv.notify_all();
  ASSERT_TRUE(feed->Window(1));  // waits until the planner has made window 1
  batch.Step(actions);
  batch.Step(actions);  // the next refresh point
  EXPECT_GE(batch.window(), 1u);
}

}  // namespace
}  // namespace wingman::worker
