// Checkpoints: bit-exact round trip; files of another architecture, torn, corrupt or foreign files
// are rejected with a message that says what is wrong.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "learner/nn/checkpoint.h"

namespace wingman::learner::nn {
namespace {

namespace fs = std::filesystem;

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("wingman_ckpt_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

template <class Fn>
std::string ErrorOf(Fn&& fn) {
  try {
    fn();
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

TEST_F(CheckpointTest, RoundTripIsBitExact) {
  const NetworkSpec spec{14, 5, {84, 32}, Activation::kReLU, Head::kDueling};
  QNetwork net(spec);
  net.Initialize(Init::kOrthogonal, 42);
  const fs::path file = dir_ / "net.ckpt";
  SaveCheckpoint(file, net, R"({"algo":"dueling","updates":7})");
  QNetwork loaded(spec);
  LoadCheckpoint(file, &loaded);
  ASSERT_EQ(loaded.parameter_count(), net.parameter_count());
  EXPECT_EQ(std::memcmp(loaded.parameters().data(), net.parameters().data(),
                        net.parameters().size() * sizeof(float)), 0);
  const Checkpoint ckpt = ReadCheckpoint(file);
  EXPECT_EQ(ckpt.architecture, spec.ToString());
  EXPECT_EQ(ckpt.metadata, R"({"algo":"dueling","updates":7})");
  // Same bytes when saved again.
  SaveCheckpoint(dir_ / "again.ckpt", loaded, ckpt.metadata);
  EXPECT_EQ(ReadAll(file), ReadAll(dir_ / "again.ckpt"));
}

TEST_F(CheckpointTest, WrongArchitectureIsRejected) {
  QNetwork net(NetworkSpec{3, 5, {84, 32}, Activation::kReLU, Head::kQ});
  net.Initialize(Init::kHe, 1);
  SaveCheckpoint(dir_ / "thesis.ckpt", net, "{}");
  QNetwork other(NetworkSpec{3, 5, {64, 64}, Activation::kReLU, Head::kQ});
  const std::string msg = ErrorOf([&] { LoadCheckpoint(dir_ / "thesis.ckpt", &other); });
  EXPECT_NE(msg.find("hidden=84,32"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected"), std::string::npos) << msg;
  QNetwork dueling(NetworkSpec{3, 5, {84, 32}, Activation::kReLU, Head::kDueling});
  EXPECT_THROW(LoadCheckpoint(dir_ / "thesis.ckpt", &dueling), CheckpointError);
}

TEST_F(CheckpointTest, TruncatedCorruptAndForeignFilesAreRejected) {
  QNetwork net(NetworkSpec{3, 5, {16}, Activation::kTanh, Head::kQ});
  net.Initialize(Init::kXavier, 2);
  const std::string bytes = EncodeCheckpoint(net, "{}");
  // Every proper prefix (a torn write) is rejected, never accepted with garbage.
  for (size_t n = 0; n < bytes.size(); n += 7) {
    EXPECT_THROW(DecodeCheckpoint(bytes.substr(0, n), "torn"), CheckpointError) << n;
  }
  const std::string truncated = ErrorOf([&] { DecodeCheckpoint(bytes.substr(0, bytes.size() - 9), "t.ckpt"); });
  EXPECT_NE(truncated.find("truncated"), std::string::npos) << truncated;
  // A flipped bit in the weights fails the CRC.
  std::string flipped = bytes;
  flipped[bytes.size() - 20] ^= 0x10;
  const std::string crc = ErrorOf([&] { DecodeCheckpoint(flipped, "f.ckpt"); });
  EXPECT_NE(crc.find("CRC"), std::string::npos) << crc;
  // Trailing bytes, a foreign file, a future version.
  EXPECT_THROW(DecodeCheckpoint(bytes + "x", "x"), CheckpointError);
  const std::string magic = ErrorOf([&] { DecodeCheckpoint("hello world, not a checkpoint", "h"); });
  EXPECT_NE(magic.find("magic"), std::string::npos) << magic;
  std::string future = bytes;
  future[8] = 2;
  const std::string version = ErrorOf([&] { DecodeCheckpoint(future, "v"); });
  EXPECT_NE(version.find("version 2"), std::string::npos) << version;
  // Missing file.
  EXPECT_THROW(ReadCheckpoint(dir_ / "missing.ckpt"), CheckpointError);
}

TEST(Crc32, KnownValue) {
  EXPECT_EQ(Crc32("123456789", 9), 0xCBF43926u);  // the standard check value of CRC-32/IEEE
}

TEST(FlatParameters, CopyInAndOut) {
  QNetwork a(NetworkSpec{3, 5, {84, 32}, Activation::kReLU, Head::kQ});
  a.Initialize(Init::kHe, 5);
  std::vector<float> flat(a.parameters().begin(), a.parameters().end());
  QNetwork b(a.spec());
  b.SetParameters(flat);
  Eigen::MatrixXf obs = Eigen::MatrixXf::Random(3, 7);
  EXPECT_TRUE(Eigen::MatrixXf(a.Forward(obs)).isApprox(Eigen::MatrixXf(b.Forward(obs))));
  flat.pop_back();
  EXPECT_THROW(b.SetParameters(flat), std::invalid_argument);
}

}  // namespace
}  // namespace wingman::learner::nn
