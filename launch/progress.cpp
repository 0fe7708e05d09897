#include "launch/progress.h"

#include <fmt/format.h>

#include <cstdio>
#include <fstream>

#include "launch/run_children.h"

namespace wingman::launch {

void ReadProgress(const std::filesystem::path& metrics_file, Progress* progress) {
  std::ifstream in(metrics_file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      nlohmann::json j = nlohmann::json::parse(line);
      if (j.value("type", "") == "learner")
        progress->learner = std::move(j);
      else if (j.value("type", "") == "eval")
        progress->eval = std::move(j);
    } catch (const nlohmann::json::exception&) {  // a line being written
    }
  }
}

std::string FormatProgress(const Progress& progress, double wall_s, uint32_t workers,
                           uint64_t restarts) {
  if (progress.learner.is_null()) {
    return fmt::format("\r[{:5.0f} s] starting learner and {} workers...", wall_s, workers);
  }
  const auto& l = progress.learner;
  const double eval =
      progress.eval.is_null() ? -1 : progress.eval["eval"].value("success_rate", 0.0);
  const uint64_t stalled = l["inbox"].value("workers_stalled", uint64_t{0});
  return fmt::format(
      "\r[{:5.0f} s] env steps {:9} ({:7.0f}/s)  updates {:8} ({:5.0f}/s)  episodes {:7}  "
      "train success {:.2f}  eval {}  workers alive {}/{}{}  restarts {}  lost {}   ",
      wall_s, l["env_steps"].get<unsigned long>(), l["env_steps_per_s"].get<double>(),
      l["updates"].get<unsigned long>(), l["updates_per_s"].get<double>(),
      l["episodes"].get<unsigned long>(), l["train_success_rate"].get<double>(),
      eval < 0 ? "  -  " : fmt::format("{:.3f}", eval),
      l["inbox"]["workers_alive"].get<unsigned long>(), workers,
      stalled ? fmt::format(" ({} stalled)", stalled) : "", restarts,
      l["inbox"]["lost_batches"].get<unsigned long>());
}

RunDisplay::RunDisplay(const std::filesystem::path& run_dir, uint32_t workers, bool open_browser)
    : metrics_file_(run_dir / "metrics.jsonl"),
      dashboard_url_file_(run_dir / "dashboard.url"),
      workers_(workers),
      open_browser_(open_browser) {}

void RunDisplay::Poll(bool dashboard_running, uint64_t worker_restarts) {
  if (dashboard_running && dashboard_url_.empty()) {
    dashboard_url_ = AnnounceDashboard(dashboard_url_file_, open_browser_);
  }
  const auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  if (seconds(Clock::now() - last_) < 1.0) return;
  ReadProgress(metrics_file_, &progress_);
  std::fputs(
      FormatProgress(progress_, seconds(Clock::now() - t0_), workers_, worker_restarts).c_str(),
      stderr);
  last_ = Clock::now();
}

}  // namespace wingman::launch
