#include "common/run_dir.h"

#include <fcntl.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <stdexcept>
#include <system_error>

#include "common/tensorboard.h"

namespace wingman {

namespace fs = std::filesystem;

RunDir::RunDir(fs::path root) : root_(std::move(root)) {
  std::error_code ec;
  for (const auto& dir : {root_, logs_dir(), checkpoints_dir()}) {
    fs::create_directories(dir, ec);
    if (ec) throw std::runtime_error("run folder '" + dir.string() + "': " + ec.message());
  }
}

JsonlWriter RunDir::OpenMetrics(bool tensorboard) const {
  std::unique_ptr<RecordSink> sink;
  if (tensorboard) sink = std::make_unique<TensorBoardWriter>(tensorboard_dir());
  return JsonlWriter(metrics_file(), std::move(sink));
}

std::string RunDir::NewRunName(const std::string& prefix) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y%m%d-%H%M%S", &tm);
  return prefix + "-" + buf;
}

void WriteFileAtomic(const fs::path& path, std::string_view data) {
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "open " + tmp.string());
  size_t written = 0;
  while (written < data.size()) {
    const ssize_t n = ::write(fd, data.data() + written, data.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::system_error(err, std::generic_category(), "write " + tmp.string());
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::system_error(err, std::generic_category(), "fsync " + tmp.string());
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::system_error(err, std::generic_category(), "rename to " + path.string());
  }
  // Make the rename itself durable.
  const int dir = ::open(path.parent_path().empty() ? "." : path.parent_path().c_str(),
                         O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

JsonlWriter::JsonlWriter(const fs::path& path, std::unique_ptr<RecordSink> sink)
    : sink_(std::move(sink)) {
  file_ = std::fopen(path.c_str(), "a");
  if (!file_) throw std::runtime_error("cannot open '" + path.string() + "' for appending");
}

JsonlWriter::~JsonlWriter() {
  if (file_) std::fclose(file_);
}

void JsonlWriter::Write(const nlohmann::json& object) {
  if (!file_) return;
  Append(object.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), &object);
}

void JsonlWriter::WriteLine(std::string_view line) {
  if (!file_) return;
  if (!sink_) return Append(line, nullptr);
  const nlohmann::json object = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  Append(line, object.is_discarded() ? nullptr : &object);
}

void JsonlWriter::Append(std::string_view line, const nlohmann::json* object) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::fwrite(line.data(), 1, line.size(), file_);
  std::fputc('\n', file_);
  std::fflush(file_);
  if (sink_ && object) sink_->Write(*object);
}

void SetupLogging(const fs::path& file, const std::string& level) {
  std::vector<spdlog::sink_ptr> sinks;
  sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  if (!file.empty()) {
    sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(file.string(), false));
  }
  auto logger = std::make_shared<spdlog::logger>("wingman", sinks.begin(), sinks.end());
  logger->set_level(spdlog::level::from_str(level));
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

}  // namespace wingman
