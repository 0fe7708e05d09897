// Training-state checkpoints (learner/learner_state.h): a learner restored from a checkpoint
// continues bit-identically to one that never stopped (networks, Adam moments and step, target
// network, counters, sampling RNG, replay buffer); every torn or flipped file is detected; the
// reader falls back to the newest whole file; only the newest `keep` files are kept.
#include "learner/learner_state.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace wingman::learner
