// Planning the runs of `wingman compare` and running each as a child process of this program
// (report/compare_jobs.h).
#include "report/compare_jobs.h"

#include <spdlog/spdlog.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <functional>
#include <optional>
#include <sstream>
#include <thread>

namespace wingman::report {

namespace fs = std::filesystem;

namespace {

std::string Quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

volatile std::sig_atomic_t g_interrupted = 0;
void OnInterrupt(int) { g_interrupted = 1; }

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

// Why a row's resolved config cannot run over DDS ("" when it can). Every config the learner
// accepts runs over DDS now (the workers compute n-step returns, as Ape-X actors do); kept as the
// one place a future restriction goes.
std::string WhyNotOverDds(const AppConfig&) { return ""; }

}  // namespace

std::vector<std::string> SplitList(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep)) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

fs::path SelfExe() { return fs::read_symlink("/proc/self/exe"); }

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

void PassOnInterrupts() {
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
}

ChildResult RunChild(const std::vector<std::string>& argv, const fs::path& log, double limit_s) {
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

bool Accepts(const std::vector<std::string>& args, const fs::path& scratch) {
  std::vector<std::string> argv = {SelfExe().string()};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back("--print-config");
  return RunChild(argv, scratch, 120).exit_code == 0;
}

std::vector<std::string> TrainArgsOf(const CompareJob& job, const AppConfig& c, const UserConfigArgs& user,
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

std::vector<CompareJob> PlanJobs(const AppConfig& c, const UserConfigArgs& user, bool have_launch,
                          const fs::path& scratch, std::vector<std::string>* absent,
                          std::vector<std::string>* notes) {
  std::vector<std::string> sweep_values = {""};
  std::string sweep_key, sweep_short;
  if (!c.compare.sweep.empty()) {
    const auto eq = c.compare.sweep.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError("--sweep '" + c.compare.sweep + "': use key=v1,v2,...");
    sweep_short = c.compare.sweep.substr(0, eq);
    sweep_key = ResolveSweepKey(sweep_short);
    sweep_values = SplitList(c.compare.sweep.substr(eq + 1), ',');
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
  std::vector<CompareJob> jobs;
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
        CompareJob j{r.label, r.algo, r.preset_file, r.preset, sweep_key, v, transport, r.extra, uint64_t(s), ""};
        j.name = r.label + (v.empty() ? "" : "-" + sweep_short + "=" + v) + "-seed" + std::to_string(s);
        jobs.push_back(j);
      }
    }
  }
  return jobs;
}

}  // namespace wingman::report
