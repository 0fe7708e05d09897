// Run folders: every run writes one folder with its resolved config, logs, metrics and checkpoints.
//
//   runs/NAME/
//     config.yaml        the resolved config (defaults <- file <- --set)
//     logs/              one log file per process (learner.log, worker-0.log, ...)
//     metrics.jsonl      one JSON object per line (learner metrics, evaluations, episodes)
//     tensorboard/       the numbers of metrics.jsonl as TensorBoard scalars (common/tensorboard.h)
//     checkpoints/       checkpoints, written atomically
//     summary.json       written at the end of the run
#pragma once

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

namespace wingman {

class JsonlWriter;

// Receives every object that a JsonlWriter writes, in the order written, under the writer's lock
// (TensorBoardWriter, common/tensorboard.h, turns metrics.jsonl records into scalars).
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual void Write(const nlohmann::json& object) = 0;
};

class RunDir {
 public:
  // Creates (or reopens) the folder and its sub-folders. Throws std::runtime_error on failure.
  explicit RunDir(std::filesystem::path root);

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path config_file() const { return root_ / "config.yaml"; }
  std::filesystem::path metrics_file() const { return root_ / "metrics.jsonl"; }
  std::filesystem::path summary_file() const { return root_ / "summary.json"; }
  std::filesystem::path logs_dir() const { return root_ / "logs"; }
  std::filesystem::path checkpoints_dir() const { return root_ / "checkpoints"; }
  std::filesystem::path tensorboard_dir() const { return root_ / "tensorboard"; }

  // The writer of the run's metrics records: metrics.jsonl (appended) and, with `tensorboard`,
  // a new event file under tensorboard_dir() with the same records' numbers. Every process that
  // writes metrics records opens them here.
  JsonlWriter OpenMetrics(bool tensorboard) const;

  // A fresh name for a new run: <prefix>-YYYYmmdd-HHMMSS.
  static std::string NewRunName(const std::string& prefix);

 private:
  std::filesystem::path root_;
};

// Writes `data` to `path` atomically: temporary file in the same folder, fsync, rename.
// A reader sees either the old file or the new one, never a torn one.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view data);

// Appends one JSON object per line; thread-safe; each line is flushed. A `sink`, when given,
// receives every object after its line is written.
class JsonlWriter {
 public:
  JsonlWriter() = default;
  explicit JsonlWriter(const std::filesystem::path& path,
                       std::unique_ptr<RecordSink> sink = nullptr);
  ~JsonlWriter();
  JsonlWriter(const JsonlWriter&) = delete;
  JsonlWriter& operator=(const JsonlWriter&) = delete;

  void Write(const nlohmann::json& object);
  // One JSON object already as text, no newline; the sink gets it parsed.
  void WriteLine(std::string_view line);
  bool is_open() const { return file_ != nullptr; }

 private:
  void Append(std::string_view line, const nlohmann::json* object);

  std::mutex mutex_;
  std::FILE* file_ = nullptr;
  std::unique_ptr<RecordSink> sink_;
};

// Logs to the console (stderr) and, when `file` is not empty, to that file too.
void SetupLogging(const std::filesystem::path& file, const std::string& level = "info");

}  // namespace wingman
