// Run folders: every run writes one folder with its resolved config, logs, metrics and checkpoints.
//
//   runs/NAME/
//     config.yaml        the resolved config (defaults <- file <- --set)
//     logs/              one log file per process (learner.log, worker-0.log, ...)
//     metrics.jsonl      one JSON object per line (learner metrics, evaluations, episodes)
//     checkpoints/       checkpoints, written atomically
//     summary.json       written at the end of the run
#pragma once

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <string_view>

namespace wingman {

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

  // A fresh name for a new run: <prefix>-YYYYmmdd-HHMMSS.
  static std::string NewRunName(const std::string& prefix);

 private:
  std::filesystem::path root_;
};

// Writes `data` to `path` atomically: temporary file in the same folder, fsync, rename.
// A reader sees either the old file or the new one, never a torn one.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view data);

// Appends one JSON object per line; thread-safe; each line is flushed.
class JsonlWriter {
 public:
  JsonlWriter() = default;
  explicit JsonlWriter(const std::filesystem::path& path);
  ~JsonlWriter();
  JsonlWriter(const JsonlWriter&) = delete;
  JsonlWriter& operator=(const JsonlWriter&) = delete;

  void Write(const nlohmann::json& object);
  void WriteLine(std::string_view line);  // one JSON object already as text, no newline
  bool is_open() const { return file_ != nullptr; }

 private:
  std::mutex mutex_;
  std::FILE* file_ = nullptr;
};

// Logs to the console (stderr) and, when `file` is not empty, to that file too.
void SetupLogging(const std::filesystem::path& file, const std::string& level = "info");

}  // namespace wingman
