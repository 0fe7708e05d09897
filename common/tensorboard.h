// TensorBoard event files, written without TensorFlow or a protobuf library.
//
// An event file is a sequence of TFRecords, each one serialized tensorflow.Event
// (tensorboard/compat/proto/event.proto):
//
//   record = uint64 length (little endian) | uint32 masked_crc32c(length bytes)
//          | data[length]                 | uint32 masked_crc32c(data)
//   masked_crc32c(x) = ((c >> 15) | (c << 17)) + 0xa282ead8,  c = CRC-32C(x) (Castagnoli, RFC 3720)
//
// The first event carries file_version = "brain.Event:2"; every later one a Summary of
// simple_value scalars:
//
//   Event   { double wall_time = 1; int64 step = 2; string file_version = 3; Summary summary = 5; }
//   Summary { repeated Value value = 1; }
//   Value   { string tag = 1; float simple_value = 2; }
//
// Fields are written in field-number order and left out at their proto3 default (wall_time 0,
// step 0), as a protobuf library writes them.
//
// TensorBoardWriter turns each metrics.jsonl record (common/metrics_record.h) into one event:
// step = the record's env_steps (a record without one takes the last step written), tag =
// "<record kind>/<scalar name>" ("learner/loss", "eval/success_rate").
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/run_dir.h"

namespace wingman {

// CRC-32C (Castagnoli polynomial 0x1EDC6F41, reflected), as TFRecord uses it.
uint32_t Crc32c(std::string_view data);
// TFRecord's masked CRC: rotate right by 15 bits, add 0xa282ead8.
uint32_t MaskCrc32c(uint32_t crc);
// One TFRecord: length, masked CRC of the length, data, masked CRC of the data.
std::string FrameRecord(std::string_view data);

// Serialized Event protos.
std::string EncodeFileVersionEvent(double wall_time, std::string_view version);
std::string EncodeScalarsEvent(double wall_time, int64_t step,
                               const std::vector<std::pair<std::string, float>>& scalars);

// Writes runs/NAME/tensorboard/events.out.tfevents.<unix time>.<hostname>, one event per record,
// flushed as each record arrives so that TensorBoard shows a run while it trains.
// JsonlWriter serializes the calls to Write(); the class itself takes no lock.
class TensorBoardWriter : public RecordSink {
 public:
  // Creates `dir` and a new event file in it. Throws std::runtime_error on failure.
  explicit TensorBoardWriter(const std::filesystem::path& dir);
  ~TensorBoardWriter() override;
  TensorBoardWriter(const TensorBoardWriter&) = delete;
  TensorBoardWriter& operator=(const TensorBoardWriter&) = delete;

  // One event with the record's scalars; a record without scalars writes nothing.
  void Write(const nlohmann::json& record) override;

  const std::filesystem::path& file() const { return file_; }
  // Events that could not be written (disk full, ...): logged once, counted, not thrown, so a
  // full disk does not stop training.
  int64_t failed_writes() const { return failed_writes_; }

 private:
  void Append(const std::string& event);

  std::filesystem::path file_;
  std::FILE* out_ = nullptr;
  int64_t last_step_ = 0;
  int64_t failed_writes_ = 0;
};

}  // namespace wingman
