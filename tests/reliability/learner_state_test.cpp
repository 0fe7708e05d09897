// Training-state checkpoints (learner/learner_state.h): a learner restored from a checkpoint
// continues bit-identically to one that never stopped (networks, Adam moments and step, target
// network, counters, sampling RNG, replay buffer; for A3C and PPO the network, optimiser,
// version and PPO's mini-batch RNG); every torn or flipped file is detected; the
// reader falls back to the newest whole file; only the newest `keep` files are kept.
#include "learner/learner_state.h"

#include <gtest/gtest.h>

#include "tests/learner/actor_critic_toy_envs.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

namespace wingman::learner {
namespace {

namespace fs = std::filesystem;
using nn::CheckpointError;

constexpr int kObs = 6, kActions = 5;

class LearnerStateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("wingman_state_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

nn::NetworkSpec Spec() { return {kObs, kActions, {16, 8}, nn::Activation::kReLU, nn::Head::kQ}; }

DqnOptions Options() {
  DqnOptions o;
  o.batch_size = 8;
  o.target_update = "soft";
  o.tau = 0.05;
  return o;
}

ReplayOptions ReplayOpts(bool prioritized) {
  ReplayOptions r;
  r.capacity = 64;  // small: the ring wraps within the test
  r.prioritized = prioritized;
  return r;
}

// Random transitions from a fixed seed.
void Fill(ReplayBuffer* replay, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g;
  std::vector<float> s(kObs), s2(kObs);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kObs; ++k) s[k] = g(rng), s2[k] = g(rng);
    replay->Add(s, static_cast<int32_t>(rng() % kActions), g(rng), s2, rng() % 7 == 0);
  }
}

// `updates` sampled updates, as the learner process runs them.
void Train(QLearner* learner, ReplayBuffer* replay, std::mt19937_64* rng, int updates) {
  Batch batch;
  for (int i = 0; i < updates; ++i) {
    replay->Sample(learner->options().batch_size, 0.5, *rng, &batch);
    const UpdateMetrics m = learner->Update(batch);
    if (m.accepted && replay->prioritized())
      replay->UpdatePriorities(batch.indices, learner->td_abs());
  }
}

StateFile Save(const QLearner& learner, const ReplayBuffer& replay, const std::mt19937_64& rng) {
  StateFile f;
  f.Put("meta", R"({"updates": 1})");
  PutQLearner(learner, &f);
  PutRng("rng.sample", rng, &f);
  PutReplay(replay, &f);
  return f;
}

bool SameParams(std::span<const float> a, std::span<const float> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

class ResumeIsExact : public LearnerStateTest, public ::testing::WithParamInterface<bool> {};

TEST_P(ResumeIsExact, RestoredLearnerContinuesBitIdentically) {
  const bool prioritized = GetParam();
  for (const char* algo : {"dqn", "ddqn", "dueling"}) {
    SCOPED_TRACE(algo);
    auto a = MakeQLearner(algo, Options(), Spec(), nn::Init::kHe, 7);
    ReplayBuffer replay_a(kObs, ReplayOpts(prioritized));
    std::mt19937_64 rng_a(11);
    Fill(&replay_a, 100, 1);  // wraps the 64-slot ring
    Train(a.get(), &replay_a, &rng_a, 40);

    const fs::path file = WriteStateCheckpoint(dir_, a->updates(), Save(*a, replay_a, rng_a), 3);
    // A fresh process: other seeds everywhere, then the checkpoint.
    auto b = MakeQLearner(algo, Options(), Spec(), nn::Init::kHe, 999);
    ReplayBuffer replay_b(kObs, ReplayOpts(prioritized));
    std::mt19937_64 rng_b(12345);
    const StateFile loaded = StateFile::Read(file);
    RestoreQLearner(loaded, b.get());
    RestoreRng(loaded, "rng.sample", &rng_b);
    RestoreReplay(loaded, kActions, &replay_b);
    EXPECT_EQ(b->updates(), a->updates());
    EXPECT_EQ(b->optimizer().steps(), a->optimizer().steps());
    EXPECT_EQ(replay_b.size(), replay_a.size());
    EXPECT_EQ(replay_b.added(), replay_a.added());

    // Both go on with the same new data: identical to the last bit (Adam moments and step,
    // target network and sampling RNG included; a missing piece makes them drift at once).
    Fill(&replay_a, 10, 2);
    Fill(&replay_b, 10, 2);
    Train(a.get(), &replay_a, &rng_a, 30);
    Train(b.get(), &replay_b, &rng_b, 30);
    EXPECT_TRUE(SameParams(a->online().parameters(), b->online().parameters()));
    EXPECT_TRUE(SameParams(a->target().parameters(), b->target().parameters()));
    EXPECT_EQ(Save(*a, replay_a, rng_a).Encode(), Save(*b, replay_b, rng_b).Encode());
  }
}
INSTANTIATE_TEST_SUITE_P(Replay, ResumeIsExact, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "prioritized" : "uniform"; });

TEST_F(LearnerStateTest, WithoutOptimizerStateTheRunDrifts) {
  // The test above can fail: a learner given only the weights (as a .wnet file would) diverges.
  auto a = MakeQLearner("ddqn", Options(), Spec(), nn::Init::kHe, 7);
  ReplayBuffer replay(kObs, ReplayOpts(false));
  Fill(&replay, 64, 1);
  std::mt19937_64 rng_a(11);
  Train(a.get(), &replay, &rng_a, 40);
  auto b = MakeQLearner("ddqn", Options(), Spec(), nn::Init::kHe, 7);
  b->online().SetParameters(a->online().parameters());
  b->SetTargetParameters(a->target().parameters());
  std::mt19937_64 rng_b = rng_a;
  Train(a.get(), &replay, &rng_a, 5);
  Train(b.get(), &replay, &rng_b, 5);
  EXPECT_FALSE(SameParams(a->online().parameters(), b->online().parameters()));
}

TEST_F(LearnerStateTest, EveryTruncationAndEveryBitFlipIsDetected) {
  auto a = MakeQLearner("ddqn", Options(), Spec(), nn::Init::kHe, 7);
  ReplayBuffer replay(kObs, ReplayOpts(false));
  Fill(&replay, 20, 1);
  std::mt19937_64 rng(3);
  const std::string bytes = Save(*a, replay, rng).Encode();
  ASSERT_NO_THROW(StateFile::Decode(bytes, "whole"));
  // A torn write leaves a prefix: every prefix is refused.
  for (size_t n = 0; n < bytes.size(); ++n) {
    EXPECT_THROW(StateFile::Decode(bytes.substr(0, n), "torn"), CheckpointError) << n;
  }
  // One flipped bit anywhere (a byte stride keeps the test fast): the CRC catches it.
  for (size_t i = 0; i < bytes.size(); i += 7) {
    std::string bad = bytes;
    bad[i] ^= static_cast<char>(1 << (i % 8));
    EXPECT_THROW(StateFile::Decode(bad, "flipped"), CheckpointError) << i;
  }
  try {
    StateFile::Decode(bytes.substr(0, bytes.size() - 100), "runs/x/checkpoints/state-1.wstate");
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("runs/x/checkpoints/state-1.wstate"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("torn or corrupt"), std::string::npos) << e.what();
  }
}

TEST_F(LearnerStateTest, ReaderFallsBackToTheNewestWholeFileAndKeepsTheNewest) {
  auto a = MakeQLearner("dqn", Options(), Spec(), nn::Init::kHe, 7);
  ReplayBuffer replay(kObs, ReplayOpts(false));
  Fill(&replay, 20, 1);
  std::mt19937_64 rng(3);
  for (uint64_t u : {100, 200, 300, 400, 500})
    WriteStateCheckpoint(dir_, u, Save(*a, replay, rng), 3);
  std::vector<fs::path> files = ListStateCheckpoints(dir_);
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0], StatePath(dir_, 500));
  EXPECT_EQ(files[2], StatePath(dir_, 300));
  // The newest is torn (as if the disk lost its tail), a temporary of a dead writer is left.
  const std::string whole = ReadAll(files[0]);
  std::ofstream(files[0], std::ios::binary | std::ios::trunc) << whole.substr(0, whole.size() / 2);
  std::ofstream(dir_ / "state-000000000600.wstate.tmp.999999999") << "partial";
  EXPECT_EQ(RemoveStaleTemporaries(dir_), 1);
  std::vector<std::string> skipped;
  auto found = FindLatestState(dir_, &skipped);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->path, StatePath(dir_, 400));
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_NE(skipped[0].find("state-000000000500.wstate"), std::string::npos) << skipped[0];
}

TEST_F(LearnerStateTest, OtherArchitectureOrLearnerIsRefusedByName) {
  auto a = MakeQLearner("ddqn", Options(), Spec(), nn::Init::kHe, 7);
  ReplayBuffer replay(kObs, ReplayOpts(false));
  std::mt19937_64 rng(3);
  const StateFile f = StateFile::Decode(Save(*a, replay, rng).Encode(), "f.wstate");
  nn::NetworkSpec wide = Spec();
  wide.hidden = {32, 8};
  auto other = MakeQLearner("ddqn", Options(), wide, nn::Init::kHe, 7);
  try {
    RestoreQLearner(f, other.get());
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("architecture"), std::string::npos) << e.what();
  }
  auto dqn = MakeQLearner("dqn", Options(), Spec(), nn::Init::kHe, 7);
  EXPECT_THROW(RestoreQLearner(f, dqn.get()), CheckpointError);
  ReplayBuffer bigger(kObs, ReplayOptions{});
  EXPECT_THROW(RestoreReplay(f, kActions, &bigger), CheckpointError);
}

TEST_F(LearnerStateTest, ReplayRestoreRefusesValuesNoAddWouldStore) {
  ReplayBuffer replay(kObs, ReplayOpts(false));
  Fill(&replay, 10, 1);
  std::string bytes = replay.Serialize();
  ReplayBuffer fresh(kObs, ReplayOpts(false));
  // An action outside [0, 3) when the network has 3 actions.
  EXPECT_THROW(fresh.Restore(bytes, 1), std::invalid_argument);
  EXPECT_EQ(fresh.size(), 0);
  // A NaN observation (first float of the obs block, after the 53-byte header).
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bytes.data() + 53, &nan, sizeof(nan));
  EXPECT_THROW(fresh.Restore(bytes, kActions), std::invalid_argument);
  EXPECT_THROW(fresh.Restore(bytes.substr(0, 30), kActions), std::invalid_argument);
  EXPECT_THROW(fresh.Restore(bytes + "x", kActions), std::invalid_argument);
}

// The on-policy learners: `updates` updates on segments acted with the learner's own weights
// (PPO: one segment a batch; the actor's environment and RNG are the caller's, so two learners
// fed by two identical actors see the same data while their weights agree).
nn::ActorCriticSpec OnPolicySpec(int lstm) {
  nn::ActorCriticOptions o;
  o.hidden = {16};
  o.memory = lstm > 0 ? "lstm" : "none";
  o.lstm_size = lstm;
  return nn::ActorCriticSpec::From(o, 3, 5);
}

// `shadow` (may be null) acts alongside with the same weights, so that it stays the actor's twin.
template <class Learner>
void TrainOnPolicy(Learner* learner, OnPolicyActor* actor, int updates,
                   OnPolicyActor* shadow = nullptr) {
  RolloutSegment seg, ignored;
  for (int i = 0; i < updates; ++i) {
    actor->SetWeights(learner->network().parameters(), learner->version());
    actor->Collect(8, &seg);
    if (shadow) {
      shadow->SetWeights(learner->network().parameters(), learner->version());
      shadow->Collect(8, &ignored);
    }
    learner->SetProgress(0.1 * i / updates);  // the annealed learning rate moves too
    if constexpr (std::is_same_v<Learner, PpoLearner>) {
      ASSERT_TRUE(learner->Add(seg));
      ASSERT_TRUE(learner->Update().updated);
    } else {
      ASSERT_TRUE(learner->Update(seg).accepted);
    }
  }
}

template <class Learner, class Options, class Put, class Restore>
void ExpectOnPolicyResumeIsExact(const Options& options, int lstm, const fs::path& dir, Put put,
                                 Restore restore) {
  const auto spec = OnPolicySpec(lstm);
  Learner a(options, spec, 7);
  testing::CueEnv env_a(4, 3, true, 2), env_b(4, 3, true, 2);
  OnPolicyActor actor_a(spec, &env_a, 3), actor_b(spec, &env_b, 3);  // twins
  TrainOnPolicy(&a, &actor_a, 6, &actor_b);
  StateFile f;
  put(a, &f);
  const fs::path file = WriteStateCheckpoint(dir, a.version(), f, 3);
  Learner b(options, spec, 999);  // a fresh process: another seed, then the checkpoint
  restore(StateFile::Read(file), &b);
  EXPECT_EQ(b.version(), a.version());
  EXPECT_EQ(b.optimizer().steps(), a.optimizer().steps());
  TrainOnPolicy(&a, &actor_a, 5);
  TrainOnPolicy(&b, &actor_b, 5);
  EXPECT_TRUE(SameParams(a.network().parameters(), b.network().parameters()));
  StateFile fa, fb;
  put(a, &fa);
  put(b, &fb);
  EXPECT_EQ(fa.Encode(), fb.Encode());
}

TEST_F(LearnerStateTest, RestoredOnPolicyLearnersContinueBitIdentically) {
  for (int lstm : {0, 8}) {
    SCOPED_TRACE("lstm " + std::to_string(lstm));
    PpoOptions ppo;
    ppo.minibatches = 4;  // the shuffle RNG matters
    ExpectOnPolicyResumeIsExact<PpoLearner>(
        ppo, lstm, dir_, [](const PpoLearner& l, StateFile* f) { PutPpoLearner(l, f); },
        [](const StateFile& f, PpoLearner* l) { RestorePpoLearner(f, l); });
    for (const char* optimizer : {"adam", "rmsprop"}) {
      SCOPED_TRACE(optimizer);
      A3cOptions a3c;
      a3c.optimizer = optimizer;
      ExpectOnPolicyResumeIsExact<A3cLearner>(
          a3c, lstm, dir_, [](const A3cLearner& l, StateFile* f) { PutA3cLearner(l, f); },
          [](const StateFile& f, A3cLearner* l) { RestoreA3cLearner(f, l); });
    }
  }
}

TEST_F(LearnerStateTest, WithoutTheMinibatchRngPpoDrifts) {
  // The test above can fail: a PPO learner restored without its shuffling RNG diverges.
  const auto spec = OnPolicySpec(0);
  PpoOptions ppo;
  ppo.minibatches = 4;
  PpoLearner a(ppo, spec, 7);
  testing::CueEnv env_a(4, 3, true, 2), env_b(4, 3, true, 2);
  OnPolicyActor actor_a(spec, &env_a, 3), actor_b(spec, &env_b, 3);
  TrainOnPolicy(&a, &actor_a, 3, &actor_b);
  StateFile f;
  PutPpoLearner(a, &f);
  PpoLearner b(ppo, spec, 999);
  RestorePpoLearner(f, &b);
  b.mutable_rng().seed(999);
  TrainOnPolicy(&a, &actor_a, 2);
  TrainOnPolicy(&b, &actor_b, 2);
  EXPECT_FALSE(SameParams(a.network().parameters(), b.network().parameters()));
}

TEST_F(LearnerStateTest, OnPolicyStateOfAnotherLearnerOrArchitectureIsRefused) {
  PpoLearner ppo(PpoOptions{}, OnPolicySpec(0), 1);
  StateFile f;
  PutPpoLearner(ppo, &f);
  A3cLearner a3c(A3cOptions{}, OnPolicySpec(0), 1);
  try {
    RestoreA3cLearner(f, &a3c);
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("learner 'ppo'"), std::string::npos) << e.what();
  }
  PpoLearner lstm(PpoOptions{}, OnPolicySpec(8), 1);
  EXPECT_THROW(RestorePpoLearner(f, &lstm), CheckpointError);
  f.Put("learner.counters", "short");
  EXPECT_THROW(RestorePpoLearner(f, &ppo), CheckpointError);
}

}  // namespace
}  // namespace wingman::learner
