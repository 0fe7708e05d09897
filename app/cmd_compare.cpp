// `wingman compare --algos dqn,ddqn,dueling,a3c,ppo[,ppo-lstm] --seeds 3 --budget STEPS
//                  --workers N --out report/ [--sweep key=v1,v2,...] [--preset FILE]...`
// Runs every algorithm x seed (x sweep value), each a child process of this program: over DDS
// (`wingman launch`) where that command exists and the algorithm runs on it, else in-process
// (`wingman train --transport inproc`); the report says which. Resumes: a run whose
// eval/held-out.json exists is skipped, one with a summary.json is only evaluated. Each run is
// then evaluated on the held-out starts (report/evaluation.h) and the report is written
// (report/report.h). A preset (a config file, or the name of one in deploy/presets/) is an extra
// row: its own algorithm and settings, labelled by the file's stem, with the same seeds and
// budget. A single preset's `compare:` section is compare's own config under the command line's
// flags: `wingman compare --preset thesis` runs the thesis' protocol that way (its places apart,
// the three epsilon decays of figs. 6.6-6.7, five seeds).
// Every run has a wall-clock limit (compare.run_timeout_s); a run stopped by it is evaluated from
// its newest checkpoint and marked timed out in compare.json, and the report keeps it apart.
#include <spdlog/spdlog.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "app/command.h"
#include "common/run_dir.h"
#include "report/evaluation.h"
#include "report/report.h"

namespace wingman::app {

std::vector<report::RunData> LoadRunFolders(const std::vector<std::string>& dirs);  // cmd_report.cpp

namespace {

namespace fs = std::filesystem;

struct CompareArgs {
  ConfigArgs config;
  std::string algos, sweep, out, transport;
  std::vector<std::string> presets;
  int seeds = 0, workers = 0;
  int64_t budget = 0;
};

struct Job {
  std::string label, algo, preset_file, preset, sweep_key, sweep_value, transport;
  std::vector<std::string> extra_sets;  // e.g. ppo-lstm's memory, a split run's place
  uint64_t seed = 1;
  std::string name;
};

std::string Quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep)) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

fs::path SelfExe() { return fs::read_symlink("/proc/self/exe"); }

// A --preset: a file as given, else a name of deploy/presets/NAME.yaml.
std::string PresetFile(const std::string& p) {
  if (fs::is_regular_file(p)) return p;
  const bool name = p.find('/') == std::string::npos && fs::path(p).extension().empty();
  const fs::path named = fs::path(WINGMAN_PRESETS_DIR) / (p + ".yaml");
  if (name && fs::is_regular_file(named)) return named.string();
  std::string known;
  if (fs::is_directory(WINGMAN_PRESETS_DIR)) {
    for (const auto& e : fs::directory_iterator(WINGMAN_PRESETS_DIR)) {
      if (e.path().extension() == ".yaml") known += (known.empty() ? "" : ", ") + e.path().stem().string();
    }
  }
  throw ConfigError("--preset '" + p + "': no such file" +
                    (name ? " and no preset of that name in " + std::string(WINGMAN_PRESETS_DIR) +
                                " (presets: " + known + ")"
                          : ""));
}

volatile std::sig_atomic_t g_interrupted = 0;
void OnInterrupt(int) { g_interrupted = 1; }

struct ChildResult {
  int exit_code = 0;       // the exit status, 128 + signal if killed
  bool timed_out = false;  // stopped by compare at the wall-clock limit
};

// Runs argv (stdout and stderr to `log`) in its own process group, so that at `limit_s` (0: none)
// the whole run (a launcher and its learner and workers) can be stopped: SIGINT first (the
// launcher then stops its children and writes its summary), SIGKILL to the group 30 s later.
// A Ctrl-C of compare is passed on the same way and then rethrown as an error.
ChildResult RunChild(const std::vector<std::string>& argv, const fs::path& log, double limit_s = 0) {
  std::string line;
  for (const auto& a : argv) line += (line.empty() ? "" : " ") + Quote(a);
  spdlog::debug("compare: {} > {}", line, log.string());
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("compare: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    std::vector<char*> cargv;
    for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
    cargv.push_back(nullptr);
    ::execv(cargv[0], cargv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here: the child may not have run yet when we signal it
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  std::optional<Clock::time_point> sent_int;
  ChildResult result;
  bool interrupted = false;
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) throw std::runtime_error("compare: waitpid failed");
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!sent_int && (g_interrupted || (limit_s > 0 && elapsed >= limit_s))) {
      interrupted = g_interrupted != 0;
      result.timed_out = !interrupted;
      if (result.timed_out) spdlog::warn("compare: {} still running after {:.0f} s: stopped", log.string(), limit_s);
      ::kill(-pid, SIGINT);
      sent_int = Clock::now();
    } else if (sent_int && Clock::now() - *sent_int > std::chrono::seconds(30)) {
      ::kill(-pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ::kill(-pid, SIGKILL);  // anything of the run's group still left (a worker that ignored SIGINT)
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (interrupted) throw std::runtime_error("compare: interrupted (the current run was stopped)");
  return result;
}

// Does this build's `wingman <command> [args] --print-config` accept these arguments?
bool Accepts(const std::vector<std::string>& args, const fs::path& scratch) {
  std::vector<std::string> argv = {SelfExe().string()};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back("--print-config");
  return RunChild(argv, scratch, 120).exit_code == 0;
}

// The full key of a sweep key: itself if it is a config key, else the unique key ending in it.
std::string ResolveSweepKey(const std::string& key) {
  AppConfig defaults;
  const YAML::Node tree = EncodeConfig(defaults);
  std::vector<std::string> matches;
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& n, const std::string& prefix) {
    for (const auto& kv : n) {
      const std::string k = prefix + kv.first.as<std::string>();
      if (kv.second.IsMap()) walk(kv.second, k + ".");
      else if (k == key || (k.size() > key.size() && k.compare(k.size() - key.size() - 1, std::string::npos, "." + key) == 0))
        matches.push_back(k);
    }
  };
  walk(tree, "");
  if (std::find(matches.begin(), matches.end(), key) != matches.end()) return key;
  if (matches.size() != 1) {
    std::string all;
    for (const auto& m : matches) all += " " + m;
    throw ConfigError("--sweep key '" + key + "': " +
                      (matches.empty() ? std::string("no such config key") : "ambiguous, it matches" + all));
  }
  return matches[0];
}

// The user's --config and --set go to every run (a preset's file replaces --config).
std::vector<std::string> TrainArgsOf(const Job& job, const AppConfig& c, const ConfigArgs& user,
                                     const fs::path& runs) {
  const int64_t eval_every = c.compare.eval_every > 0 ? c.compare.eval_every : std::max<int64_t>(1, c.compare.budget / 8);
  std::vector<std::string> a;
  auto set = [&](const std::string& kv) { a.push_back("--set"); a.push_back(kv); };
  if (job.transport == "dds") {
    // `wingman launch` stops at train.budget env steps, no target-success stop, so every run of
    // the comparison gets the same budget; its wall-clock stop is compare's run limit (the learner
    // then stops cleanly, writes its final checkpoint and stop_reason "time").
    a = {"launch"};
    const std::string file = job.preset_file.empty() ? user.file : job.preset_file;
    if (!file.empty()) a.insert(a.end(), {"--config", file});
    a.insert(a.end(), {"--algo", job.algo, "--workers", std::to_string(c.compare.workers)});
    set("transport.kind=dds");
    set("train.budget=" + std::to_string(c.compare.budget));
    set("launch.max_seconds=" + std::to_string(c.compare.RunTimeout()));
    set("launch.target_success=0");
  } else {
    a = {"train", "--transport", "inproc"};
    const std::string file = job.preset_file.empty() ? user.file : job.preset_file;
    if (!file.empty()) a.insert(a.end(), {"--config", file});
    a.insert(a.end(), {"--algo", job.algo, "--budget", std::to_string(c.compare.budget)});
    set("train.eval_every=" + std::to_string(eval_every));
  }
  // A run stopped at the wall-clock limit is evaluated from its newest checkpoint.
  set("train.checkpoint_every=" + std::to_string(eval_every));
  set("eval.episodes=" + std::to_string(c.compare.periodic_episodes));
  set("seed=" + std::to_string(job.seed));
  set("run.dir=" + runs.string());
  set("run.name=" + job.name);
  for (const auto& s : user.sets) set(s);
  if (!job.sweep_key.empty()) set(job.sweep_key + "=" + job.sweep_value);
  // Over DDS the workers use Ape-X's fixed eps_i unless told otherwise: a sweep of an explore.*
  // key (e.g. epsilon_decay, figs. 6.6/6.7) must reach them.
  if (job.transport == "dds" && job.sweep_key.rfind("explore.", 0) == 0) set("launch.exploration=config");
  for (const auto& s : job.extra_sets) set(s);
  return a;
}

// Why a row's resolved config cannot run over DDS ("" when it can). Every config the learner
// accepts runs over DDS now (the workers compute n-step returns, as Ape-X actors do); kept as the
// one place a future restriction goes.
std::string WhyNotOverDds(const AppConfig&) { return ""; }

std::vector<Job> PlanJobs(const AppConfig& c, const ConfigArgs& user, bool have_launch,
                          const fs::path& scratch, std::vector<std::string>* absent,
                          std::vector<std::string>* notes) {
  std::vector<std::string> sweep_values = {""};
  std::string sweep_key, sweep_short;
  if (!c.compare.sweep.empty()) {
    const auto eq = c.compare.sweep.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError("--sweep '" + c.compare.sweep + "': use key=v1,v2,...");
    sweep_short = c.compare.sweep.substr(0, eq);
    sweep_key = ResolveSweepKey(sweep_short);
    sweep_values = Split(c.compare.sweep.substr(eq + 1), ',');
    if (sweep_values.empty()) throw ConfigError("--sweep '" + c.compare.sweep + "': no values");
  }
  struct Row { std::string label, algo, preset_file, preset; std::vector<std::string> extra; };
  std::vector<Row> rows;
  for (const std::string& a : c.compare.algos) {
    if (a == "ppo-lstm") rows.push_back({a, "ppo", "", "", {"ppo.network.memory=lstm"}});
    else rows.push_back({a, a, "", "", {}});
  }
  for (const std::string& name : c.compare.presets) {
    const std::string p = PresetFile(name);
    const AppConfig preset = ResolveConfig<AppConfig>(p, {});
    rows.push_back({fs::path(p).stem().string(), preset.train.algo, p, fs::path(p).stem().string(), {}});
  }
  if (c.compare.split_places) {  // each row once per place, on that place alone
    std::vector<Row> split;
    for (const Row& r : rows) {
      const AppConfig rc = ResolveConfig<AppConfig>(r.preset_file.empty() ? user.file : r.preset_file, user.sets);
      for (const std::string& place : rc.scenarios.places) {
        Row one = r;
        one.label = r.label + "-" + place;
        one.extra.push_back("scenarios.places=[" + place + "]");
        split.push_back(std::move(one));
      }
    }
    rows = std::move(split);
  }
  std::vector<Job> jobs;
  for (const Row& r : rows) {
    std::vector<std::string> probe = {"train", "--algo", r.algo};
    for (const auto& s : r.extra) probe.insert(probe.end(), {"--set", s});
    const bool inproc_ok = Accepts(probe, scratch);
    std::vector<std::string> launch_probe = {"launch", "--algo", r.algo};
    for (const auto& s : r.extra) launch_probe.insert(launch_probe.end(), {"--set", s});
    std::vector<std::string> sets = user.sets;
    sets.insert(sets.end(), r.extra.begin(), r.extra.end());
    sets.push_back("train.algo=" + r.algo);
    const std::string why_not = WhyNotOverDds(
        ResolveConfig<AppConfig>(r.preset_file.empty() ? user.file : r.preset_file, sets));
    const bool dds_ok = have_launch && why_not.empty() && Accepts(launch_probe, scratch);
    std::string transport = c.compare.transport;
    if (transport == "auto") {
      transport = dds_ok ? "dds" : "inproc";
      if (have_launch && !why_not.empty()) notes->push_back(r.label + " in-process (" + why_not + ")");
    }
    if (transport == "dds" && !why_not.empty()) {
      throw ConfigError("--transport dds: " + r.label + " cannot run over DDS: " + why_not +
                        " (use --transport auto)");
    }
    if ((transport == "dds" && !dds_ok) || (transport == "inproc" && !inproc_ok)) {
      absent->push_back(r.label + " (`wingman " + (transport == "dds" ? "launch" : "train --algo " + r.algo) +
                        "` is not available in this build)");
      continue;
    }
    for (const std::string& v : sweep_values) {
      for (int s = 1; s <= c.compare.seeds; ++s) {
        Job j{r.label, r.algo, r.preset_file, r.preset, sweep_key, v, transport, r.extra, uint64_t(s), ""};
        j.name = r.label + (v.empty() ? "" : "-" + sweep_short + "=" + v) + "-seed" + std::to_string(s);
        jobs.push_back(j);
      }
    }
  }
  return jobs;
}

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
void RunJob(const Job& job, const AppConfig& c, const ConfigArgs& user, const fs::path& runs,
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
  report::EvalRequest req;
  req.checkpoint = ckpt;
  req.episodes = c.compare.eval_episodes;
  req.envs = c.compare.eval_envs;
  req.seed = rc.seed;
  req.scenarios = ScenarioOptionsOf(rc);
  req.env = rc.env;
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

int RunCompare(const CompareArgs& args, const std::string& command_line) {
  std::vector<std::string> extra;
  if (!args.algos.empty()) {
    std::string list;
    for (const auto& a : Split(args.algos, ',')) list += (list.empty() ? "" : ",") + a;
    extra.push_back("compare.algos=[" + list + "]");
  }
  if (args.seeds > 0) extra.push_back("compare.seeds=" + std::to_string(args.seeds));
  if (args.budget > 0) extra.push_back("compare.budget=" + std::to_string(args.budget));
  if (args.workers > 0) extra.push_back("compare.workers=" + std::to_string(args.workers));
  if (!args.transport.empty()) extra.push_back("compare.transport=" + args.transport);
  if (!args.sweep.empty()) extra.push_back("compare.sweep=\"" + args.sweep + "\"");
  if (!args.presets.empty()) {
    std::string list;
    for (const auto& p : args.presets) list += (list.empty() ? "\"" : ",\"") + p + "\"";
    extra.push_back("compare.presets=[" + list + "]");
  }
  if (!args.out.empty()) extra.push_back("report.out=" + args.out);
  if (!args.config.file.empty() && !args.presets.empty()) {
    throw ConfigError("wingman compare: --config and --preset both give a run's config file; "
                      "put the --config settings into the preset or use --set");
  }
  // One preset: its compare section (the protocol it is meant to be run with) is compare's config.
  ConfigArgs own = args.config;
  if (args.presets.size() == 1) own.file = PresetFile(args.presets[0]);
  AppConfig c = ResolveAppConfig(own, extra);
  if (MaybePrintConfig(args.config, c)) return kExitOk;
  for (const auto& a : c.compare.algos) {
    static const std::vector<std::string> known = {"dqn", "ddqn", "dueling", "a3c", "a2c", "ppo", "ppo-lstm"};
    if (std::find(known.begin(), known.end(), a) == known.end())
      throw ConfigError("--algos: unknown algorithm '" + a + "' (dqn, ddqn, dueling, a3c, a2c, ppo, ppo-lstm)");
  }
  if (!args.config.file.empty() && !c.compare.presets.empty()) {
    throw ConfigError("wingman compare: --config and compare.presets both give a run's config "
                      "file; put the --config settings into the preset or use --set");
  }
  for (const auto& kv : args.config.sets) {
    if (kv.rfind("run.dir=", 0) == 0 || kv.rfind("run.name=", 0) == 0) {
      throw ConfigError("wingman compare: --set " + kv + ": compare names its runs and keeps them in "
                        "OUT/runs (choose the folder with --out)");
    }
  }
  const fs::path out = c.report.out, runs = out / "runs";
  fs::create_directories(runs);
  std::signal(SIGINT, OnInterrupt);  // passed on to the running child's process group
  std::signal(SIGTERM, OnInterrupt);
  const fs::path scratch = runs / ".probe.log";
  const bool have_launch = Accepts({"launch"}, scratch);
  std::vector<std::string> absent;
  std::vector<std::string> transport_notes;
  const std::vector<Job> jobs = PlanJobs(c, args.config, have_launch, scratch, &absent, &transport_notes);
  for (const auto& n : transport_notes) spdlog::warn("compare: {}", n);
  fs::remove(scratch);
  for (const auto& a : absent) spdlog::warn("compare: not run: {}", a);
  if (jobs.empty()) throw ConfigError("wingman compare: none of the requested algorithms can run in this build");
  std::map<std::string, std::unique_ptr<planner::ScenarioLibrary>> libraries;
  std::vector<std::string> dirs;
  std::map<std::string, int> by_transport;
  for (const Job& j : jobs) {
    RunJob(j, c, args.config, runs, &libraries);
    dirs.push_back((runs / j.name).string());
    ++by_transport[j.transport];
  }
  report::ReportOptions options;
  options.out_dir = out;
  options.title = c.report.title;
  options.command = command_line;
  std::ostringstream notes;
  notes << jobs.size() << " runs of " << c.compare.budget << " environment steps each (" << c.compare.seeds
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
  options.notes = notes.str();
  const report::ReportResult r = report::WriteReport(LoadRunFolders(dirs), options);
  std::cout << (out / "index.html").string() << ": " << r.rows.size() << " groups, " << r.figures.size()
            << " figures\n" << r.reading;
  return kExitOk;
}

CommandRun Setup(CLI::App& cmd) {
  auto args = std::make_shared<CompareArgs>();
  AddConfigOptions(cmd, args->config);
  cmd.add_option("--algos", args->algos, "comma-separated: dqn,ddqn,dueling,a3c,ppo,ppo-lstm (compare.algos)");
  cmd.add_option("--seeds", args->seeds, "seeds per algorithm (compare.seeds)");
  cmd.add_option("--budget", args->budget, "environment steps per run (compare.budget)");
  cmd.add_option("--workers", args->workers, "worker processes of a DDS run (compare.workers)");
  cmd.add_option("--transport", args->transport, "auto | inproc | dds (compare.transport)");
  cmd.add_option("--sweep", args->sweep, "key=v1,v2,...: every run for each value (compare.sweep)");
  cmd.add_option("--preset", args->presets,
                 "config file or preset name run as an extra row; one preset's compare section is "
                 "compare's config (--preset thesis: the thesis' protocol)");
  cmd.add_option("--out", args->out, "report folder; runs go to OUT/runs (report.out)");
  return [args] {
    std::string line = "wingman compare";
    if (!args->algos.empty()) line += " --algos " + args->algos;
    if (args->seeds) line += " --seeds " + std::to_string(args->seeds);
    if (args->budget) line += " --budget " + std::to_string(args->budget);
    if (args->workers) line += " --workers " + std::to_string(args->workers);
    if (!args->transport.empty()) line += " --transport " + args->transport;
    if (!args->sweep.empty()) line += " --sweep " + args->sweep;
    for (const auto& p : args->presets) line += " --preset " + p;
    if (!args->out.empty()) line += " --out " + args->out;
    return RunCompare(*args, line);
  };
}

}  // namespace

WINGMAN_COMMAND(compare, "compare", "train and evaluate algorithms x seeds, then write the comparison report",
                91, Setup);

}  // namespace wingman::app
