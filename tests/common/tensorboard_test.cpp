// TensorBoard event files (common/tensorboard.h) against the CRC-32C test vectors of RFC 3720
// (B.4) and the common "123456789" check value, a bit-at-a-time CRC written from the polynomial,
// and protobuf encodings worked out by hand from the wire format. The Python test
// tensorboard_events_test.py parses a real run's file with TensorBoard's own .proto definitions.
#include "common/tensorboard.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

namespace wingman {
namespace {

namespace fs = std::filesystem;

// CRC-32C one bit at a time, straight from the reflected polynomial 0x82F63B78.
uint32_t BitwiseCrc32c(std::string_view data) {
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : data) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0x82F63B78u & (0u - (c & 1u)));
  }
  return ~c;
}

uint32_t ReadLe32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(s[at + i]);
  return v;
}

uint64_t ReadLe64(const std::string& s, size_t at) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(s[at + i]);
  return v;
}

uint32_t ReferenceMask(uint32_t c) { return ((c >> 15) | (c << 17)) + 0xa282ead8u; }

// Splits an event file into its records, checking both CRCs of each with the bitwise CRC.
std::vector<std::string> ReadRecords(const std::string& bytes) {
  std::vector<std::string> records;
  size_t at = 0;
  while (at < bytes.size()) {
    EXPECT_LE(at + 12, bytes.size());
    if (at + 12 > bytes.size()) break;
    const uint64_t n = ReadLe64(bytes, at);
    EXPECT_EQ(ReadLe32(bytes, at + 8), ReferenceMask(BitwiseCrc32c(bytes.substr(at, 8))));
    EXPECT_LE(at + 12 + n + 4, bytes.size());
    if (at + 12 + n + 4 > bytes.size()) break;
    records.push_back(bytes.substr(at + 12, n));
    EXPECT_EQ(ReadLe32(bytes, at + 12 + n), ReferenceMask(BitwiseCrc32c(records.back())));
    at += 12 + n + 4;
  }
  return records;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Crc32c, KnownVectors) {
  EXPECT_EQ(Crc32c(""), 0x00000000u);
  EXPECT_EQ(Crc32c("123456789"), 0xE3069283u);
  EXPECT_EQ(Crc32c(std::string(32, '\0')), 0x8A9136AAu);    // RFC 3720 B.4: 32 bytes of zeros
  EXPECT_EQ(Crc32c(std::string(32, '\xff')), 0x62A8AB43u);  // 32 bytes of ones
  std::string up, down;
  for (int i = 0; i < 32; ++i) {
    up.push_back(static_cast<char>(i));
    down.push_back(static_cast<char>(31 - i));
  }
  EXPECT_EQ(Crc32c(up), 0x46DD794Eu);    // 00 01 ... 1f
  EXPECT_EQ(Crc32c(down), 0x113FDB5Cu);  // 1f 1e ... 00
}

TEST(Crc32c, MatchesBitwiseDefinitionOnRandomBytes) {
  std::mt19937 rng(7);
  for (int len : {1, 3, 8, 255, 4096}) {
    std::string s(len, '\0');
    for (char& c : s) c = static_cast<char>(rng());
    EXPECT_EQ(Crc32c(s), BitwiseCrc32c(s)) << "length " << len;
  }
}

TEST(Crc32c, MaskRotatesRightBy15AndAddsTheConstant) {
  EXPECT_EQ(MaskCrc32c(0u), 0xa282ead8u);
  EXPECT_EQ(MaskCrc32c(1u), 0xa282ead8u + (1u << 17));
  EXPECT_EQ(MaskCrc32c(0x80000000u), 0xa282ead8u + (1u << 16));
  EXPECT_EQ(MaskCrc32c(0xE3069283u), ReferenceMask(0xE3069283u));
}

TEST(TfRecord, FramesLengthCrcDataCrc) {
  const std::string framed = FrameRecord("abc");
  ASSERT_EQ(framed.size(), 8u + 4u + 3u + 4u);
  EXPECT_EQ(framed.substr(0, 8), std::string("\x03\0\0\0\0\0\0\0", 8));  // length, little endian
  EXPECT_EQ(ReadLe32(framed, 8), ReferenceMask(BitwiseCrc32c(framed.substr(0, 8))));
  EXPECT_EQ(framed.substr(12, 3), "abc");
  EXPECT_EQ(ReadLe32(framed, 15), ReferenceMask(BitwiseCrc32c("abc")));
  EXPECT_EQ(FrameRecord("").size(), 16u);
}

TEST(TensorBoardEvent, FileVersionEncodedByHand) {
  // 09 <double 2.0 = 0x4000000000000000>, step 0 left out, 1a 0d "brain.Event:2"
  const std::string expected = std::string("\x09\0\0\0\0\0\0\0\x40\x1a\x0d", 11) + "brain.Event:2";
  EXPECT_EQ(EncodeFileVersionEvent(2.0, "brain.Event:2"), expected);
}

TEST(TensorBoardEvent, DefaultFieldsAreLeftOutAsProto3Does) {
  EXPECT_EQ(EncodeFileVersionEvent(0.0, "v"), std::string("\x1a\x01v", 3));
  EXPECT_EQ(EncodeScalarsEvent(0.0, 0, {}), std::string("\x2a\x00", 2));
}

TEST(TensorBoardEvent, ScalarEncodedByHand) {
  // wall_time 1.5 = 0x3FF8000000000000; step 300 = varint ac 02;
  // summary (field 5, 12 bytes) = value (field 1, 10 bytes) = tag "a/b" + simple_value 0.5f
  // (0x3F000000).
  const std::string expected(
      "\x09\x00\x00\x00\x00\x00\x00\xf8\x3f"
      "\x10\xac\x02"
      "\x2a\x0c"
      "\x0a\x0a"
      "\x0a\x03"
      "a/b"
      "\x15\x00\x00\x00\x3f",
      9 + 3 + 2 + 2 + 5 + 5);
  EXPECT_EQ(EncodeScalarsEvent(1.5, 300, {{"a/b", 0.5f}}), expected);
}

TEST(TensorBoardEvent, NegativeStepIsTenByteVarint) {
  const std::string e = EncodeScalarsEvent(1.0, -1, {});
  // 09 + 8 bytes, then 10 ff ff ff ff ff ff ff ff ff 01, then the empty summary 2a 00.
  EXPECT_EQ(e.substr(9), std::string("\x10\xff\xff\xff\xff\xff\xff\xff\xff\xff\x01\x2a\x00", 13));
}

TEST(TensorBoardWriter, OneEventPerRecordWithScalarsAndTheLastStepForRecordsWithout) {
  const fs::path dir = fs::temp_directory_path() / "wingman_tensorboard_test";
  fs::remove_all(dir);
  fs::path file;
  {
    TensorBoardWriter w(dir);
    file = w.file();
    w.Write({{"type", "learner"}, {"env_steps", 1000}, {"loss", 0.25}});
    w.Write({{"type", "resume"}, {"skipped", 2}});             // no env_steps: step 1000
    w.Write({{"type", "learner"}, {"note", "strings only"}});  // no scalars: no event
    EXPECT_EQ(w.failed_writes(), 0);
  }
  EXPECT_EQ(file.parent_path(), dir);
  EXPECT_EQ(file.filename().string().rfind("events.out.tfevents.", 0), 0u) << file;
  const std::vector<std::string> records = ReadRecords(ReadAll(file));
  ASSERT_EQ(records.size(), 3u);  // file_version + two scalar events
  EXPECT_NE(records[0].find("brain.Event:2"), std::string::npos);
  EXPECT_EQ(records[1].substr(9, 3), "\x10\xe8\x07");  // step 1000
  EXPECT_NE(records[1].find("learner/env_steps"), std::string::npos);
  EXPECT_NE(records[1].find("learner/loss"), std::string::npos);
  EXPECT_EQ(records[2].substr(9, 3), "\x10\xe8\x07");
  EXPECT_NE(records[2].find("resume/skipped"), std::string::npos);
}

TEST(TensorBoardWriter, TwoWritersInOneSecondGetTwoFiles) {
  const fs::path dir = fs::temp_directory_path() / "wingman_tensorboard_two_test";
  fs::remove_all(dir);
  TensorBoardWriter a(dir), b(dir);
  EXPECT_NE(a.file(), b.file());
}

TEST(RunDir, OpenMetricsWritesTheSameRecordsToTensorBoard) {
  const fs::path root = fs::temp_directory_path() / "wingman_open_metrics_test";
  fs::remove_all(root);
  RunDir dir(root);
  {
    JsonlWriter metrics = dir.OpenMetrics(true);
    metrics.Write({{"type", "eval"}, {"env_steps", 5}, {"success_rate", 0.5}});
    metrics.WriteLine(R"({"type": "eval", "env_steps": 6, "success_rate": 0.75})");
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir.tensorboard_dir())) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u);
  const std::vector<std::string> records = ReadRecords(ReadAll(files[0]));
  ASSERT_EQ(records.size(), 3u);
  EXPECT_NE(records[2].find("eval/success_rate"), std::string::npos);

  const fs::path off = fs::temp_directory_path() / "wingman_open_metrics_off_test";
  fs::remove_all(off);
  RunDir plain(off);
  plain.OpenMetrics(false).Write({{"type", "eval"}, {"env_steps", 5}});
  EXPECT_FALSE(fs::exists(plain.tensorboard_dir()));
  EXPECT_TRUE(fs::exists(plain.metrics_file()));
}

}  // namespace
}  // namespace wingman
