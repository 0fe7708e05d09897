// `wingman compare`'s runs, their evaluation and the report (report/compare.h).
#include "report/compare.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "common/run_dir.h"
#include "report/compare_jobs.h"
#include "report/evaluation.h"
#include "report/run_eval.h"
#include "report/run_folders.h"

namespace wingman::report {
namespace {

namespace fs = std::filesystem;

// summary.json's stop_reason ("" without one): budget | time | target | signal | stopped.
std::string StopReason(const fs::path& dir) {
  try {
    std::ifstream in(dir / "summary.json");
    if (!in) return "";
    return nlohmann::json::parse(in).value("stop_reason", "budget");
  } catch (const nlohmann::json::exception&) {
    return "";
  }
}

// A run trained to its end: summary.json written, and not by a launcher stopped with a signal
// (`wingman launch` writes one on Ctrl-C too, with stop_reason "signal").
bool Finished(const fs::path& dir) {
  if (!fs::exists(dir / "summary.json")) return false;
  try {
    std::ifstream in(dir / "summary.json");
    const nlohmann::json s = nlohmann::json::parse(in);
    const std::string reason = s.value("stop_reason", "budget");
    return reason != "signal" && reason != "stopped";
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

// Trains (unless done) and evaluates (unless done) one job; writes compare.json.
void RunJob(const CompareJob& job, const AppConfig& c, const UserConfigArgs& user, const fs::path& runs,
            std::map<std::string, std::unique_ptr<planner::ScenarioLibrary>>* libraries) {
  const fs::path dir = runs / job.name;
  if (fs::exists(dir / "eval" / "held-out.json")) {
    spdlog::info("compare: {} already evaluated, skipped", job.name);
    return;
  }
  bool timed_out = false;
  if (!Finished(dir)) {
    if (fs::exists(dir)) {  // a run that did not finish: its metrics would mix with the new ones
      spdlog::warn("compare: {} did not finish before (no summary.json, or stopped by a signal): "
                   "trained again", job.name);
      fs::remove_all(dir);
    }
    std::vector<std::string> argv = {SelfExe().string()};
    for (const auto& a : TrainArgsOf(job, c, user, runs)) argv.push_back(a);
    spdlog::info("compare: training {} ({}, {} env steps, limit {:.0f} s)", job.name, job.transport,
                 c.compare.budget, c.compare.RunTimeout());
    // Over DDS the learner itself stops at the limit (launch.max_seconds); compare stops the
    // launcher only if it is still there 120 s later (final evaluation, a hung process).
    const double limit = c.compare.RunTimeout() + (job.transport == "dds" ? 120.0 : 0.0);
    const ChildResult rc = RunChild(argv, runs / (job.name + ".log"), limit);
    timed_out = rc.timed_out || StopReason(dir) == "time";
    if (!timed_out && (rc.exit_code != 0 || !fs::exists(dir / "summary.json"))) {
      throw std::runtime_error("compare: run " + job.name + " failed (exit " + std::to_string(rc.exit_code) +
                               "), see " + (runs / (job.name + ".log")).string());
    }
  } else {
    timed_out = StopReason(dir) == "time";
  }
  nlohmann::json meta = {{"label", job.label}, {"algo", job.algo}, {"seed", job.seed},
                         {"transport", job.transport}, {"preset", job.preset},
                         {"budget", c.compare.budget}, {"timed_out", timed_out}};
  if (timed_out) meta["run_timeout_s"] = c.compare.RunTimeout();
  if (!job.sweep_key.empty()) meta["sweep"] = {{job.sweep_key.substr(job.sweep_key.rfind('.') + 1), job.sweep_value}};
  const fs::path ckpt = report::FindCheckpoint(dir);
  if (ckpt.empty() && timed_out) {
    spdlog::warn("compare: {} timed out before its first checkpoint: not evaluated", job.name);
    WriteFileAtomic(dir / "compare.json", meta.dump(2) + "\n");
    return;
  }
  if (ckpt.empty()) throw std::runtime_error("compare: run " + job.name + " wrote no checkpoint");
  if (timed_out) spdlog::warn("compare: {} timed out: evaluated from {}", job.name, ckpt.string());
  AppConfig rc = ResolveConfig<AppConfig>((dir / "config.yaml").string(), {});
  EvalRequest req = EvalRequestOf(rc);
  req.checkpoint = ckpt;
  req.episodes = c.compare.eval_episodes;
  req.envs = c.compare.eval_envs;
  const std::string key = YAML::Dump(EncodeConfig(req.scenarios)) + YAML::Dump(EncodeConfig(rc.map)) +
                          YAML::Dump(EncodeConfig(rc.planner)) + std::to_string(rc.seed);
  auto& lib = (*libraries)[key];
  if (!lib) lib = std::make_unique<planner::ScenarioLibrary>(req.scenarios, req.seed);
  const nlohmann::json e = report::EvaluateCheckpoint(req, *lib, dir / "eval");
  spdlog::info("compare: {} held-out success {:.3f} ({} episodes)", job.name, e["success_rate"].get<double>(),
               e["episodes"].get<int64_t>());
  meta["checkpoint"] = ckpt.filename().string();
  WriteFileAtomic(dir / "compare.json", meta.dump(2) + "\n");
}

// Compare's own settings that the runs cannot follow.
void CheckRequest(const CompareRequest& request) {
  const AppConfig& c = request.config;
  for (const auto& a : c.compare.algos) {
    static const std::vector<std::string> known = {"dqn", "ddqn", "dueling", "a3c", "a2c", "ppo", "ppo-lstm"};
    if (std::find(known.begin(), known.end(), a) == known.end())
      throw ConfigError("--algos: unknown algorithm '" + a + "' (dqn, ddqn, dueling, a3c, a2c, ppo, ppo-lstm)");
  }
  if (!request.user.file.empty() && !c.compare.presets.empty()) {
    throw ConfigError("wingman compare: --config and compare.presets both give a run's config "
                      "file; put the --config settings into the preset or use --set");
  }
  for (const auto& kv : request.user.sets) {
    if (kv.rfind("run.dir=", 0) == 0 || kv.rfind("run.name=", 0) == 0) {
      throw ConfigError("wingman compare: --set " + kv + ": compare names its runs and keeps them in "
                        "OUT/runs (choose the folder with --out)");
    }
  }
}

// The report's paragraph on how the runs were made.
std::string CompareNotes(const AppConfig& c, size_t runs, const std::map<std::string, int>& by_transport,
                         const std::vector<std::string>& transport_notes,
                         const std::vector<std::string>& absent) {
  std::ostringstream notes;
  notes << runs << " runs of " << c.compare.budget << " environment steps each (" << c.compare.seeds
        << " seeds); transport:";
  for (const auto& [t, n] : by_transport)
    notes << " " << n << " " << (t == "dds" ? "over DDS (wingman launch, " + std::to_string(c.compare.workers) + " workers)" : "in-process (wingman train --transport inproc)");
  notes << ". Wall-clock limit per run: " << static_cast<int64_t>(c.compare.RunTimeout())
        << " s (compare.run_timeout_s); a run stopped by it is evaluated from its last checkpoint and "
           "its group is marked timed out.";
  notes << " Final evaluation: " << c.compare.eval_episodes << " held-out episodes per run (eval/held-out.json).";
  for (const auto& n : transport_notes) notes << " " << n << ".";
  if (!absent.empty()) {
    notes << " Not run:";
    for (const auto& a : absent) notes << " " << a << ";";
  }
  return notes.str();
}

}  // namespace

CompareSummary RunCompare(const CompareRequest& request) {
  CheckRequest(request);
  const AppConfig& c = request.config;
  const fs::path out = c.report.out, runs = out / "runs";
  fs::create_directories(runs);
  PassOnInterrupts();  // passed on to the running child's process group
  const fs::path scratch = runs / ".probe.log";
  const bool have_launch = Accepts({"launch"}, scratch);
  std::vector<std::string> absent;
  std::vector<std::string> transport_notes;
  const std::vector<CompareJob> jobs = PlanJobs(c, request.user, have_launch, scratch, &absent, &transport_notes);
  for (const auto& n : transport_notes) spdlog::warn("compare: {}", n);
  fs::remove(scratch);
  for (const auto& a : absent) spdlog::warn("compare: not run: {}", a);
  if (jobs.empty()) throw ConfigError("wingman compare: none of the requested algorithms can run in this build");
  std::map<std::string, std::unique_ptr<planner::ScenarioLibrary>> libraries;
  std::vector<std::string> dirs;
  std::map<std::string, int> by_transport;
  for (const CompareJob& j : jobs) {
    RunJob(j, c, request.user, runs, &libraries);
    dirs.push_back((runs / j.name).string());
    ++by_transport[j.transport];
  }
  ReportOptions options;
  options.out_dir = out;
  options.title = c.report.title;
  options.command = request.command_line;
  options.notes = CompareNotes(c, jobs.size(), by_transport, transport_notes, absent);
  return {out / "index.html", WriteReport(LoadRunFolders(dirs), options)};
}

}  // namespace wingman::report
