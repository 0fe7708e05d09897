// Real-process fault tests (labels dds, slow): `wingman launch` on the small fixture scenario set
// (as tests/transport/launch_test.cpp), each test on its own DDS domain (180-192).
//   - workers are SIGKILLed at random every few seconds: the launcher restarts them, training
//     goes on, nothing is rejected;
//   - a PPO worker is stopped (SIGSTOP) while alive: the learner, which waits for its segment,
//     reports it stalled, the launcher restarts it, the new process takes its id back and
//     training goes on;
//   - the learner is SIGKILLed many times, at random moments and right while a checkpoint is being
//     written: every restart resumes from a whole checkpoint, none is ever torn, the counters never
//     go back by more than one checkpoint interval, the workers reconnect by themselves;
//   - the same kills for a PPO and an A3C learner (resumed above the versions the workers hold);
//   - a run stopped at its budget and resumed with a larger one continues its counters and curve
//     (DDQN and PPO);
//   - a secured run (--secure) trains;
//   - the launcher SIGKILLed: its learner, workers and dashboard stop too;
//   - the launcher SIGKILLed while its workers still plan: they stop too;
//   - a rogue participant on the run's domain runs every attack (bad samples of every kind,
//     impersonated workers, poisoned weights, a flood of another run): each is refused and
//     counted, the real workers' counters stay right, no worker loads a poisoned weight, the
//     memory stays bounded; under --secure DDS-Security refuses the rogue itself.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <thread>

#include "learner/learner_state.h"
#include "learner/nn/checkpoint.h"
#include "tests/launch/launch_fixture.h"
#include "tests/transport/kill_on_exit.h"
#include "transport/process.h"

namespace wingman {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

using namespace launch_testing;

fs::path TempDir(const std::string& name) { return TestDir("fault", name); }

// The small fixture set; one-step transitions over DDS.
std::string WriteConfig(const fs::path& dir, uint32_t domain, const std::string& extra) {
  return WriteLaunchConfig(dir, domain,
                           "replay: {capacity: 50000, n_step: 1}\n"
                           "dashboard: {launch: false}\n" +
                               extra);
}

double RssMb(pid_t pid) {
  transport::ProcessUsage u;
  return transport::ReadProcessUsage(pid, &u) ? u.rss_mb : -1;
}

// The Fast DDS shared-memory files (segment or port) whose lock `pid` holds: those it created.
std::vector<std::string> HeldShmFiles(pid_t pid) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& fd : fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
    std::error_code link_ec;
    const std::string target = fs::read_symlink(fd.path(), link_ec).string();
    if (!link_ec && target.rfind("/dev/shm/fastrtps_", 0) == 0 && target.size() > 3 &&
        target.compare(target.size() - 3, 3, "_el") == 0) {
      out.push_back(target.substr(0, target.size() - 3));
    }
  }
  return out;
}

// Workers SIGKILLed at random: restarted, training goes on, and the launcher removes the
// shared-memory files each dead worker created (transport::DdsShmJanitor).
TEST(Faults, WorkersKilledAtRandomAreRestartedAndTrainingGoesOn) {
  const fs::path dir = TempDir("workers");
  const std::string config = WriteConfig(
      dir, 181,
      "train: {algo: ddqn, budget: 1000000000, learning_starts: 2000}\n"
      "launch: {workers: 3, envs_per_worker: 4, eval_period_s: 1000000, target_success: 0, "
      "max_seconds: 45, restart_delay_s: 0.5}\n");
  const fs::path run = dir / "run";
  const pid_t launch = transport::SpawnProcess({WINGMAN_BINARY, "launch", "--config", config},
                                               (dir / "launch.out").string());
  const transport::testing::KillOnExit stop_launch(launch);
  ASSERT_TRUE(WaitUntil([&] { return LastUpdates(run / "metrics.jsonl") > 0; }, 120s));
  std::mt19937 rng(7);
  int kills = 0;
  std::vector<std::string> left_behind;  // the killed workers' shared-memory files
  const uint64_t updates_at_first_kill = LastUpdates(run / "metrics.jsonl");
  const auto until = Clock::now() + 30s;
  while (Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2000 + rng() % 2000));
    const std::vector<pid_t> workers = Children(launch, "worker");
    if (workers.empty()) continue;
    const pid_t victim = workers[rng() % workers.size()];
    const std::vector<std::string> files = HeldShmFiles(victim);
    // Held for a few of the launcher's polls (0.1 s): the launcher has seen them.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    if (::kill(victim, SIGKILL) == 0) {
      ++kills;
      left_behind.insert(left_behind.end(), files.begin(), files.end());
    }
  }
  EXPECT_EQ(WaitExit(launch), 0) << "see " << dir / "launch.out";
  // The launcher removed the shared-memory segments and ports the killed workers had created.
  EXPECT_FALSE(left_behind.empty());
  for (const std::string& f : left_behind) EXPECT_FALSE(fs::exists(f)) << f << " left behind";
  const json s = ReadJson(run / "summary.json");
  std::printf("worker kills %d: %s\n", kills, s.dump().c_str());
  EXPECT_GE(kills, 7);
  EXPECT_GE(s["worker_restarts"].get<int>(), kills - 1);  // the last kill may come at the end
  EXPECT_LE(s["worker_restarts"].get<int>(), kills);
  EXPECT_EQ(s["learner_restarts"], 0);
  EXPECT_EQ(s["stop_reason"], "time");
  for (const auto& [reason, n] : s["rejected"].items()) EXPECT_EQ(n, 0) << reason;
  EXPECT_GT(s["shm_cleaned"].get<int>(), 0);  // Fast DDS removes some dead ports itself
  // Training went on through the kills: far more updates than at the first kill.
  EXPECT_GT(s["updates"].get<uint64_t>(), updates_at_first_kill + 10000);
  EXPECT_EQ(s["final_eval"]["episodes"], 30);
  fs::remove_all(dir);
}

// The argument after `flag` on the command line of process `pid`, or empty.
std::string ArgOf(pid_t pid, const std::string& flag) {
  std::ifstream cmd("/proc/" + std::to_string(pid) + "/cmdline");
  std::string arg;
  while (std::getline(cmd, arg, '\0')) {
    if (arg == flag && std::getline(cmd, arg, '\0')) return arg;
  }
  return "";
}

// Worker `id` as the newest learner record shows it (null if it does not).
json WorkerInRecord(const fs::path& metrics, uint32_t id) {
  const auto r = Records(metrics, "learner");
  if (r.empty()) return json();
  for (const json& w : r.back()["inbox"]["workers"]) {
    if (w["id"] == id) return w;
  }
  return json();
}

bool LogHas(const fs::path& log, const std::string& text) {
  std::ifstream in(log);
  const std::string all{std::istreambuf_iterator<char>(in), {}};
  return all.find(text) != std::string::npos;
}

// A PPO run waits for every worker's segment of the current version: a worker that stops
// sending while its process lives stops the whole run unless someone notices. SIGSTOP is such a
// worker (no data, no heartbeat, the process alive); SIGCONT after the launcher's SIGTERM lets it
// end on that signal. The learner must report it stalled, the launcher restart it, the new
// process take its id back (a new participant and incarnation) and training go on.
TEST(Faults, AStalledWorkerIsReportedAndRestartedAndTrainingGoesOn) {
  const fs::path dir = TempDir("stalled");
  const std::string config = WriteConfig(
      dir, 180,
      "train: {algo: ppo, budget: 1000000000}\n"
      "launch: {workers: 2, envs_per_worker: 4, eval_period_s: 1000000, target_success: 0, "
      "max_seconds: 0}\n");
  const fs::path run = dir / "run", metrics = run / "metrics.jsonl";
  // Stalled after 15 s of the learner's waiting without a segment: a restarted worker, heard of
  // from its first heartbeat on, takes a few seconds on a loaded machine to find the learner,
  // load its weights and send its first segment.
  const pid_t launch = transport::SpawnProcess(
      {WINGMAN_BINARY, "launch", "--config", config, "--set", "transport.lost_after_s=1", "--set",
       "transport.stalled_after_lost=15"},
      (dir / "launch.out").string());
  const transport::testing::KillOnExit stop_launch(launch);
  ASSERT_TRUE(WaitUntil([&] { return LastUpdates(metrics) >= 5; }, 180s)) << "see " << dir;
  const std::vector<pid_t> workers = Children(launch, "worker");
  ASSERT_EQ(workers.size(), 2u);
  const pid_t stopped = workers[0];
  const uint32_t id = static_cast<uint32_t>(std::stoul(ArgOf(stopped, "--id")));
  ASSERT_EQ(::kill(stopped, SIGSTOP), 0);

  // The learner reports it stalled (its data stopped; it is the one the learner waits for).
  ASSERT_TRUE(WaitUntil(
      [&] {
        const json w = WorkerInRecord(metrics, id);
        return !w.is_null() && w["state"] == "stalled";
      },
      120s))
      << "see " << dir;
  const uint64_t steps_at_stall = Records(metrics, "learner").back()["env_steps"];
  // The launcher asks it to stop (SIGTERM, pending while it is stopped), then it may run on.
  ASSERT_TRUE(
      WaitUntil([&] { return LogHas(run / "logs" / "launch.log", "stopping it to restart"); }, 60s))
      << "see " << run / "logs" / "launch.log";
  ::kill(stopped, SIGCONT);
  // A new process with the same id, heard of by the learner, its data arriving again.
  pid_t replacement = -1;
  ASSERT_TRUE(WaitUntil(
      [&] {
        for (pid_t p : Children(launch, "worker")) {
          if (p != stopped && ArgOf(p, "--id") == std::to_string(id)) replacement = p;
        }
        if (replacement < 0) return false;
        const json w = WorkerInRecord(metrics, id);
        return !w.is_null() && w["pid"] == replacement && w["state"] == "alive" &&
               w["restarts"].get<int>() >= 1;
      },
      180s))
      << "see " << dir;
  // Training goes on with both workers: far more env steps than at the stall.
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto l = Records(metrics, "learner");
        return !l.empty() && l.back()["env_steps"].get<uint64_t>() > steps_at_stall + 50000;
      },
      180s))
      << "see " << dir;
  ::kill(launch, SIGINT);
  EXPECT_EQ(WaitExit(launch), 0) << "see " << dir / "launch.out";
  const json s = ReadJson(run / "summary.json");
  std::printf("stalled worker %u (pid %d), replaced by pid %d: %s\n", id, stopped, replacement,
              s.dump().c_str());
  EXPECT_GE(s["times_stalled"].get<int>(), 1);
  EXPECT_GE(s["stall_restarts"].get<int>(), 1);
  EXPECT_GE(s["worker_restarts"].get<int>(), 1);
  EXPECT_EQ(s["learner_restarts"], 0);
  for (const auto& [reason, n] : s["rejected"].items()) EXPECT_EQ(n, 0) << reason;
  EXPECT_TRUE(LogHas(run / "logs" / "launch.log", "worker " + std::to_string(id) + " (pid " +
                                                      std::to_string(stopped) + ") stopped"));
  fs::remove_all(dir);
}

// Every state checkpoint in the folder reads back whole (none torn, none unreadable). The learner
// may be running and rotating them (checkpoint.keep): a file it removed between the listing and
// the read is gone, not torn.
void ExpectAllCheckpointsWhole(const fs::path& checkpoints) {
  for (const fs::path& f : learner::ListStateCheckpoints(checkpoints)) {
    try {
      learner::StateFile::Read(f);
    } catch (const std::exception& e) {
      if (fs::exists(f)) ADD_FAILURE() << f << ": " << e.what();
    }
  }
}

bool TemporaryExists(const fs::path& checkpoints) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(checkpoints, ec)) {
    if (e.path().filename().string().find(".wstate.tmp.") != std::string::npos) return true;
  }
  return false;
}

// The learner of a launch SIGKILLed `kills` times (every other one while a checkpoint's temporary
// file exists); `every` is checkpoint.every_updates of `train_config` (checkpoint.every_s off, so
// every checkpoint is at a multiple of it).
void KillLearnerRepeatedly(const std::string& name, uint32_t domain,
                           const std::string& train_config, uint64_t every, int kills,
                           bool replay_in_checkpoint) {
  const fs::path dir = TempDir(name);
  const std::string config = WriteConfig(
      dir, domain,
      train_config + "checkpoint: {every_updates: " + std::to_string(every) +
          ", every_s: 0, keep: 3, replay: " + (replay_in_checkpoint ? "true" : "false") +
          "}\n"
          "launch: {workers: 2, envs_per_worker: 4, eval_period_s: 1000000, target_success: 0, "
          "max_seconds: 0}\n");
  const fs::path run = dir / "run", metrics = run / "metrics.jsonl";
  const fs::path checkpoints = run / "checkpoints";
  const pid_t launch = transport::SpawnProcess({WINGMAN_BINARY, "launch", "--config", config},
                                               (dir / "launch.out").string());
  const transport::testing::KillOnExit stop_launch(launch);
  std::mt19937 rng(11);
  uint64_t resumed_updates = 0;
  int during_write = 0, stale_seen = 0;
  for (int k = 0; k < kills; ++k) {
    SCOPED_TRACE("kill " + std::to_string(k));
    // Training again, past two checkpoint intervals since the (re)start. A restart costs about
    // 20 s of stalled workers (their reliable writers wait for the dead learner's reader until
    // its participant's lease runs out); 120 s leave a wide margin on a loaded machine.
    ASSERT_TRUE(WaitUntil([&] { return LastUpdates(metrics) >= resumed_updates + 2 * every; }, 120s))
        << "see " << dir;
    const std::vector<pid_t> learner = Children(launch, "learner");
    ASSERT_EQ(learner.size(), 1u);
    if (k % 2 == 1) {  // right while a checkpoint's temporary file is being written
      const bool hit = WaitUntil([&] { return TemporaryExists(checkpoints); }, 20s);
      ::kill(learner[0], SIGKILL);
      during_write += hit;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 2500));
      ::kill(learner[0], SIGKILL);
    }
    const uint64_t before = LastUpdates(metrics);  // a lower bound of the updates at the kill
    const size_t resumes = Records(metrics, "resume").size();
    ASSERT_TRUE(WaitUntil([&] { return Records(metrics, "resume").size() > resumes; }, 120s));
    const json r = Records(metrics, "resume").back();
    std::printf("kill %d (%s) at >= %lu updates: %s\n", k, k % 2 ? "during a write" : "random",
                static_cast<unsigned long>(before), r.dump().c_str());
    ASSERT_FALSE(r["checkpoint"].is_null());
    EXPECT_TRUE(r["skipped"].empty()) << r.dump();  // nothing torn under a checkpoint's name
    EXPECT_EQ(r["replay_restored"].get<bool>(), replay_in_checkpoint);
    stale_seen += r["stale_temporaries"].get<int>();
    const uint64_t u = r["updates"].get<uint64_t>();
    EXPECT_EQ(u % every, 0u);
    // Never back by more than one interval: the newest checkpoint at or below the kill is used.
    EXPECT_GE(u, before / every * every);
    EXPECT_GE(u, resumed_updates);
    resumed_updates = u;
    ExpectAllCheckpointsWhole(checkpoints);
  }
  // The workers reconnected to the last learner by themselves and took its weights (for PPO a
  // version above the ones they held, or they would wait forever): env steps went on growing.
  const uint64_t steps_at_last_resume = Records(metrics, "resume").back()["env_steps"];
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto l = Records(metrics, "learner");
        return !l.empty() && l.back()["env_steps"].get<uint64_t>() > steps_at_last_resume + 20000;
      },
      120s));
  ::kill(launch, SIGINT);
  EXPECT_EQ(WaitExit(launch), 0) << "see " << dir / "launch.out";
  const json s = ReadJson(run / "summary.json");
  std::printf("learner kills %d (%d while a checkpoint was written, %d temporaries removed): %s\n",
              kills, during_write, stale_seen, s.dump().c_str());
  EXPECT_EQ(s["learner_restarts"], kills);
  EXPECT_GE(during_write, kills / 2 - 1);
  for (const auto& [reason, n] : s["rejected"].items()) EXPECT_EQ(n, 0) << reason;
  ExpectAllCheckpointsWhole(checkpoints);
  fs::remove_all(dir);
}

// Was disabled on 2026-12-13: in two of three CI runs a restarted learner never trained again. The
// cause: the restarted learner took the killed one's DDS participant id, so its shared-memory port
// names; Fast DDS 2.9.1 recreated those "zombie" ports while the workers kept writing into the old,
// unlinked segments (seen in /proc/PID/maps of the workers as "fastrtps_port52911 (deleted)"), so
// the new learner heard nothing from them. `wingman launch` now gives every process it starts an
// id of its own (transport.participant_id).
TEST(Faults, KilledLearnerResumesFromAWholeCheckpointEveryTime) {
  KillLearnerRepeatedly("learner", 182,
                        "train: {algo: ddqn, budget: 1000000000, learning_starts: 2000}\n", 300, 12,
                        true);
}

// The same for the on-policy family: PPO (batches of the current version only, so a resumed
// learner must continue above the versions the workers hold) and A3C.
TEST(Faults, KilledPpoLearnerResumesFromAWholeCheckpointEveryTime) {
  KillLearnerRepeatedly("learner-ppo", 186, "train: {algo: ppo, budget: 1000000000}\n", 20, 4,
                        false);
}

TEST(Faults, KilledA3cLearnerResumesFromAWholeCheckpointEveryTime) {
  KillLearnerRepeatedly("learner-a3c", 187, "train: {algo: a3c, budget: 1000000000}\n", 100, 4,
                        false);
}

// A run stopped at its budget (`budget`, env steps) and resumed with twice that.
void StopAndResume(const std::string& name, uint32_t domain, const std::string& algo,
                   uint64_t budget, uint64_t every) {
  const fs::path dir = TempDir(name);
  const std::string config = WriteConfig(
      dir, domain,
      "train: {algo: " + algo + ", budget: " + std::to_string(budget) +
          ", learning_starts: 2000}\n"
          "checkpoint: {every_updates: " + std::to_string(every) + ", keep: 3}\n"
          "launch: {workers: 2, envs_per_worker: 4, eval_period_s: 1000000, target_success: 0, "
          "max_seconds: 300}\n");
  const fs::path run = dir / "run";
  pid_t launch = transport::SpawnProcess({WINGMAN_BINARY, "launch", "--config", config},
                                         (dir / "launch1.out").string());
  const transport::testing::KillOnExit stop_launch(launch);
  ASSERT_EQ(WaitExit(launch), 0) << "see " << dir / "launch1.out";
  const json first = ReadJson(run / "learner.json");
  const json s1 = ReadJson(run / "summary.json");
  const size_t records_first = Records(run / "metrics.jsonl").size();
  launch = transport::SpawnProcess(
      {WINGMAN_BINARY, "launch", "--resume", run.string(), "--set",
       "train.budget=" + std::to_string(2 * budget)},
      (dir / "launch2.out").string());
  ASSERT_EQ(WaitExit(launch), 0) << "see " << dir / "launch2.out";
  const json s2 = ReadJson(run / "summary.json");
  EXPECT_EQ(s1["run_id"], s2["run_id"]);
  const std::vector<json> all = Records(run / "metrics.jsonl");
  ASSERT_GT(all.size(), records_first);
  const json& r = all[records_first];  // the resumed learner's first record
  ASSERT_EQ(r["type"], "resume");
  EXPECT_EQ(r["updates"], first["updates"]);  // the stop wrote a checkpoint at its last update
  EXPECT_EQ(r["env_steps"], first["env_steps"]);
  EXPECT_EQ(r["episodes"], first["episodes"]);
  // One curve: every counter and the clock are monotone across the resume (equal is fine: a
  // learner waiting for its workers writes records with no new step, update or version).
  uint64_t steps = 0, updates = 0, version = 0;
  double wall = 0;
  for (const json& j : Records(run / "metrics.jsonl", "learner")) {
    EXPECT_GE(j["env_steps"].get<uint64_t>(), steps) << j.dump();
    EXPECT_GE(j["updates"].get<uint64_t>(), updates) << j.dump();
    EXPECT_GE(j["version"].get<uint64_t>(), version) << j.dump();
    EXPECT_GE(j["wall_s"].get<double>(), wall) << j.dump();
    steps = j["env_steps"], updates = j["updates"], version = j["version"], wall = j["wall_s"];
  }
  EXPECT_GT(version, first["version"].get<uint64_t>());  // the resumed learner published more
  EXPECT_GE(s2["env_steps"].get<uint64_t>(), 2 * budget);
  EXPECT_GT(s2["updates"].get<uint64_t>(), first["updates"].get<uint64_t>());
  std::printf("first: %s\nresumed: %s\n", s1.dump().c_str(), s2.dump().c_str());
  fs::remove_all(dir);
}

TEST(Faults, StoppedRunResumesWhereItStopped) { StopAndResume("resume", 183, "ddqn", 30000, 1000); }

TEST(Faults, StoppedPpoRunResumesWhereItStopped) {
  StopAndResume("resume-ppo", 188, "ppo", 300000, 20);
}

TEST(Faults, SecuredRunTrains) {
  const fs::path dir = TempDir("secure");
  const std::string config = WriteConfig(
      dir, 184,
      "train: {algo: ddqn, budget: 12000, learning_starts: 2000}\n"
      "launch: {workers: 2, envs_per_worker: 4, eval_period_s: 1000000, target_success: 0, "
      "max_seconds: 300}\n");
  const pid_t launch = transport::SpawnProcess(
      {WINGMAN_BINARY, "launch", "--config", config, "--secure"}, (dir / "launch.out").string());
  const transport::testing::KillOnExit stop_launch(launch);
  ASSERT_EQ(WaitExit(launch), 0) << "see " << dir / "launch.out";
  const fs::path run = dir / "run";
  const json s = ReadJson(run / "summary.json");
  std::printf("%s\n", s.dump().c_str());
  EXPECT_TRUE(s["secure"].get<bool>());
  EXPECT_GE(s["env_steps"].get<uint64_t>(), 12000u);
  EXPECT_GT(s["updates"].get<uint64_t>(), 0u);
  EXPECT_EQ(s["lost_batches"], 0);
  // Each process really ran with its own identity through file:// URIs.
  for (const char* role : {"learner", "worker"}) {
    std::ifstream in(run / "security" / (std::string(role) + ".xml"));
    const std::string xml{std::istreambuf_iterator<char>(in), {}};
    EXPECT_NE(xml.find("file://" + (run / "credentials" / role / "cert.pem").string()),
              std::string::npos)
        << role;
  }
  fs::remove_all(dir);
}

// A process is gone when it no longer exists or is a zombie (an orphan is re-parented to PID 1,
// which in a container need not reap it).
bool Gone(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(in, text)) return true;
  const size_t close = text.rfind(')');  // pid (comm) state ...
  return close == std::string::npos || text.substr(close + 2, 1) == "Z";
}

// The launcher SIGKILLed (it cannot stop anything itself): its learner, workers and dashboard get
// SIGTERM from the kernel (PR_SET_PDEATHSIG) and stop, whatever session they run in.
TEST(Faults, NothingOutlivesAKilledLauncher) {
  const fs::path dir = TempDir("orphans");
  const std::string config = WriteConfig(
      dir, 189,
      "train: {algo: ddqn, budget: 1000000000, learning_starts: 2000}\n"
      "launch: {workers: 2, envs_per_worker: 4, eval_period_s: 1000000, target_success: 0, "
      "max_seconds: 0, worker_nice: 5}\n");
  const fs::path run = dir / "run";
  const pid_t launch = transport::SpawnProcess(
      {WINGMAN_BINARY, "launch", "--config", config, "--set", "dashboard.launch=true", "--set",
       "dashboard.port=0", "--set", "dashboard.open_browser=false"},
      (dir / "launch.out").string());
  const transport::testing::KillOnExit stop_launch(launch);
  std::vector<pid_t> run_processes;
  ASSERT_TRUE(WaitUntil(
      [&] {
        if (LastUpdates(run / "metrics.jsonl") == 0) return false;
        const auto learner = Children(launch, "learner"), workers = Children(launch, "worker"),
                   dashboard = Children(launch, "dashboard");
        if (learner.size() != 1 || workers.size() != 2 || dashboard.size() != 1) return false;
        run_processes = learner;
        run_processes.insert(run_processes.end(), workers.begin(), workers.end());
        run_processes.push_back(dashboard[0]);
        return true;
      },
      120s))
      << "see " << dir;
  ASSERT_EQ(::kill(launch, SIGKILL), 0);
  EXPECT_EQ(WaitExit(launch), 128 + SIGKILL);
  for (pid_t pid : run_processes) {
    EXPECT_TRUE(WaitUntil([&] { return Gone(pid); }, 60s)) << "process " << pid << " outlived it";
  }
  fs::remove_all(dir);
}

// The launcher SIGKILLed while its workers (nice 5) are still planning their scenarios: each gets
// its SIGTERM while planning, and must not lose it in the exec of build/wingman-worker
// (app/cmd_worker.cpp RunWorkerProgram); should it, its ParentWatch stops it anyway.
TEST(Faults, NothingOutlivesALauncherKilledWhileItsWorkersPlan) {
  const fs::path dir = TempDir("orphans-planning");
  const std::string config = WriteConfig(
      dir, 192,
      "train: {algo: ddqn, budget: 1000000000, learning_starts: 2000}\n"
      "launch: {workers: 2, envs_per_worker: 4, eval_period_s: 1000000, target_success: 0, "
      "max_seconds: 0, worker_nice: 5}\n");
  const pid_t launch = transport::SpawnProcess({WINGMAN_BINARY, "launch", "--config", config},
                                               (dir / "launch.out").string());
  const transport::testing::KillOnExit stop_launch(launch);
  std::vector<pid_t> run_processes;
  const fs::path logs = dir / "run" / "logs";
  auto planning = [&](int id) {
    std::ifstream in(logs / ("worker-" + std::to_string(id) + ".log"));
    const std::string text{std::istreambuf_iterator<char>(in), {}};
    return text.find("preparing its training scenarios") != std::string::npos;
  };
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto learner = Children(launch, "learner"), workers = Children(launch, "worker");
        if (learner.size() != 1 || workers.size() != 2 || !planning(0) || !planning(1)) {
          return false;
        }
        run_processes = learner;
        run_processes.insert(run_processes.end(), workers.begin(), workers.end());
        return true;
      },
      60s));
  ASSERT_EQ(::kill(launch, SIGKILL), 0);
  EXPECT_EQ(WaitExit(launch), 128 + SIGKILL);
  for (pid_t pid : run_processes) {
    EXPECT_TRUE(WaitUntil([&] { return Gone(pid); }, 60s)) << "process " << pid << " outlived it";
  }
  fs::remove_all(dir);
}

// What wingman_rogue (tests/reliability/rogue_dds.cpp) said and how it ended.
struct RogueRun {
  int status = -1;
  json out;  // its JSON line
};
RogueRun RunRogue(const fs::path& dir, uint32_t domain, const std::string& run_id,
                  const std::string& obs_dim, const std::string& actions,
                  const std::vector<std::string>& extra, const std::string& name) {
  std::vector<std::string> argv = {WINGMAN_ROGUE, "--domain",  std::to_string(domain),
                                   "--run-id",    run_id,      "--obs-dim",
                                   obs_dim,       "--actions", actions};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const pid_t pid = transport::SpawnProcess(argv, (dir / name).string());
  RogueRun r;
  r.status = WaitExit(pid);
  std::ifstream in(dir / name);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '{') r.out = json::parse(line, nullptr, false);
  }
  std::printf("%s: status %d, %s\n", name.c_str(), r.status, r.out.dump().c_str());
  return r;
}

// The worker's last words (app/cmd_worker.cpp): "... {loaded} weights loaded ({rejected}
// rejected, {refused} refused), policy version {v}".
struct WorkerEnd {
  uint64_t loaded = 0, refused = 0, version = 0;
  bool found = false;
};
WorkerEnd ReadWorkerEnd(const fs::path& log_file) {
  std::ifstream log(log_file);
  const std::string text{std::istreambuf_iterator<char>(log), {}};
  std::smatch m;
  WorkerEnd e;
  const std::regex re(
      "(\\d+) weights loaded \\((\\d+) rejected, (\\d+) refused\\), policy version (\\d+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it) {
    e.loaded = std::stoull((*it)[1].str());
    e.refused = std::stoull((*it)[3].str());
    e.version = std::stoull((*it)[4].str());
    e.found = true;
  }
  return e;
}

// The network's input size and action count, from the learner's log.
bool NetworkShape(const fs::path& run, std::string* obs_dim, std::string* actions) {
  std::ifstream log(run / "logs" / "learner.log");
  const std::string text{std::istreambuf_iterator<char>(log), {}};
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("mlp-v1 in=(\\d+) .* actions=(\\d+)"))) return false;
  *obs_dim = m[1].str();
  *actions = m[2].str();
  return true;
}

// The run the rogue attacks: a 2-worker Double DQN launch (with `extra` launch arguments, e.g.
// --secure) on `domain` that trains until it is stopped. Its folder is dir/run.
pid_t LaunchRogueTarget(const fs::path& dir, uint32_t domain, const std::vector<std::string>& extra) {
  const std::string config = WriteConfig(
      dir, domain,
      "train: {algo: ddqn, budget: 1000000000, learning_starts: 2000}\n"
      "launch: {workers: 2, envs_per_worker: 4, eval_period_s: 1000000, target_success: 0, "
      "max_seconds: 0}\n");
  std::vector<std::string> argv = {WINGMAN_BINARY, "launch", "--config", config};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return transport::SpawnProcess(argv, (dir / "launch.out").string());
}

// What the rogue needs to forge the run's samples, read once the run has trained 1000 updates;
// false if it did not within 180 s.
struct RogueTarget {
  std::string run_id, obs_dim, actions;
};
bool AwaitRogueTarget(const fs::path& run, RogueTarget* t) {
  if (!WaitUntil([&] { return LastUpdates(run / "metrics.jsonl") > 1000; }, 180s)) return false;
  std::getline(std::ifstream(run / "run_id"), t->run_id);
  return NetworkShape(run, &t->obs_dim, &t->actions);
}

// A rogue participant on the run's domain, in the run's partition, with the run's topics and QoS
// (tests/reliability/rogue_dds.cpp), against a DDQN run on one host without DDS-Security:
//   - a flood of kFlood samples of another run (in that run's partition, as a second run on the
//     domain would write them): DDS never delivers them to this run's learner, which neither
//     counts nor holds them (memory measured around the flood);
//   - kCount samples of every bad kind, under worker id 900: each rejected under its reason;
//   - kCount forged samples of every kind under each real worker's id (forged restarts, a forged
//     sequence of 10^12, incarnation 2^64 - 1, episodes): all counted impersonation, and the
//     real workers' counters, pids, restarts and liveness untouched;
//   - kCount weights of each poisoned kind (NaN with the real mac, a version from the future
//     unsigned, a forged mac): no worker loads one, they follow the learner's versions;
//   - training goes on (updates after the attacks), the final network is finite.
// The throughput cost of the flood is measured by bench/rogue-flood, not asserted here.
TEST(Faults, EveryRogueAttackIsRefusedAndTrainingGoesOn) {
  constexpr uint32_t kDomain = 185;
  const fs::path dir = TempDir("rogue");
  const fs::path run = dir / "run";
  const pid_t launch = LaunchRogueTarget(dir, kDomain, {});
  const transport::testing::KillOnExit stop_launch(launch);
  RogueTarget target;
  ASSERT_TRUE(AwaitRogueTarget(run, &target));
  const std::string &run_id = target.run_id, &obs_dim = target.obs_dim, &actions = target.actions;
  const pid_t learner = Children(launch, "learner").at(0);
  std::vector<pid_t> worker_pids = Children(launch, "worker");
  ASSERT_EQ(worker_pids.size(), 2u);
  constexpr int kCount = 20, kFlood = 20000, kHuge = 5;
  std::this_thread::sleep_for(3s);  // replay and buffers settle
  const double rss_before = RssMb(learner);
  const RogueRun flood =
      RunRogue(dir, kDomain, run_id, obs_dim, actions,
               {"--attacks", "flood", "--flood", std::to_string(kFlood)}, "rogue-flood.out");
  EXPECT_EQ(flood.status, 0);
  EXPECT_EQ(flood.out["sent"].value("flood_foreign_run", 0), kFlood);
  const double rss_flood = RssMb(learner);
  const RogueRun attack = RunRogue(dir, kDomain, run_id, obs_dim, actions,
                                   {"--attacks", "bad,impersonate,weights", "--count",
                                    std::to_string(kCount), "--huge", std::to_string(kHuge)},
                                   "rogue-attacks.out");
  EXPECT_EQ(attack.status, 0);
  EXPECT_TRUE(attack.out.value("weights_seen", false));
  ASSERT_EQ(attack.out["workers"].size(), 2u) << "the rogue heard both workers";
  const double rss_bad = RssMb(learner);
  const uint64_t updates_after_attack = LastUpdates(run / "metrics.jsonl");
  ASSERT_TRUE(WaitUntil(
      [&] { return LastUpdates(run / "metrics.jsonl") > updates_after_attack + 500; }, 180s))
      << "training did not go on after the attacks";
  const json last = Records(run / "metrics.jsonl", "learner").back();
  ::kill(launch, SIGINT);
  EXPECT_EQ(WaitExit(launch), 0) << "see " << dir / "launch.out";
  const json l = ReadJson(run / "learner.json");
  const json& t = l["transport"];
  std::printf(
      "learner RSS %.1f MB before the rogue, %.1f MB after the flood, %.1f MB after the "
      "attacks; %s\n",
      rss_before, rss_flood, rss_bad, t.dump().c_str());
  // Every bad sample is refused and counted under its reason, none twice, none elsewhere; the
  // flood of the other run is not among them: DDS did not deliver it.
  EXPECT_EQ(t["rejected"]["non_finite"], 2 * kCount);         // NaN obs, inf reward
  EXPECT_EQ(t["rejected"]["bad_shape"], 2 * kCount + kHuge);  // wrong obs_dim, short, 4 MB
  EXPECT_EQ(t["rejected"]["bad_action"], 2 * kCount);         // a = A, a = -1
  EXPECT_EQ(t["rejected"]["bad_worker"], kCount);             // worker id 2^30
  EXPECT_EQ(t["rejected"]["forged_sequence"], kCount);        // gaps of 10^12
  EXPECT_EQ(t["rejected_total"], 8 * kCount + kHuge);
  EXPECT_EQ(t["foreign_run"].get<int>(), kCount);  // the forged run id in this run's partition
  // Per real worker: 2 kCount forged heartbeats, 2 kCount forged batches, kCount episodes.
  EXPECT_EQ(t["impersonation"].get<int>(), 2 * 5 * kCount);
  int rogue_rejected = -1;
  std::sort(worker_pids.begin(), worker_pids.end());
  for (const json& w : t["workers"]) {
    if (w["id"] == 900) {
      rogue_rejected = w["rejected"].get<int>();
      continue;
    }
    SCOPED_TRACE("worker " + w["id"].dump());
    EXPECT_EQ(w["impersonations"], 5 * kCount);
    EXPECT_EQ(w["restarts"], 0);
    EXPECT_EQ(w["lost_batches"], 0);
    EXPECT_EQ(w["rejected"], 0);
    EXPECT_LT(w["env_steps"].get<uint64_t>(), 1000000000000ull);
    EXPECT_TRUE(std::binary_search(worker_pids.begin(), worker_pids.end(), w["pid"].get<pid_t>()))
        << w.dump();
  }
  EXPECT_EQ(rogue_rejected, 7 * kCount + kHuge) << t["workers"].dump();
  // Both real workers alive in the last record before the stop, whatever the rogue said.
  int alive = 0;
  for (const json& w : last["inbox"]["workers"]) {
    if (w["id"] != 900) alive += w["state"] == "alive";
  }
  EXPECT_EQ(alive, 2) << last["inbox"].dump();
  // No worker ever loaded a poisoned weight: both follow the learner's own versions (the rogue's
  // start at 10^9) and refused what the rogue sent them.
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE("worker " + std::to_string(i));
    const WorkerEnd e = ReadWorkerEnd(run / "logs" / ("worker-" + std::to_string(i) + ".log"));
    ASSERT_TRUE(e.found);
    std::printf("worker %d: %lu weights loaded, %lu refused, policy version %lu\n", i,
                static_cast<unsigned long>(e.loaded), static_cast<unsigned long>(e.refused),
                static_cast<unsigned long>(e.version));
    EXPECT_GT(e.loaded, 1u);
    EXPECT_GT(e.version, 1u);
    EXPECT_LT(e.version, 1000000000u);
    EXPECT_GE(e.refused, 1u);
  }
  // Bounded memory under the flood: none of it reaches the learner (its readers are in another
  // partition); the rogue's shared-memory segment (1 MB) and the replay buffer still filling
  // (5.6 MB) remain: 40 MB with margin. A learner that kept the flood would grow by 156 MB.
  const double flood_mb = kFlood * 64.0 * (2 * std::stoi(obs_dim) + 3) * 4 / 1e6;
  std::printf("RSS growth over the flood %.1f MB (bound 40 MB; the flood itself is %.0f MB)\n",
              rss_flood - rss_before, flood_mb);
  EXPECT_GT(flood_mb, 3 * 40.0);
  EXPECT_LT(rss_flood - rss_before, 40.0);
  // The 4 MB samples are refused and their memory goes back: the transitions reader frees each
  // payload once taken (DYNAMIC history memory in deploy/qos/wingman.xml) and the learner maps
  // buffers of 256 KB or more one by one (mallopt). A learner that kept one copy of each would
  // grow by kHuge * 4 MB.
  const double huge_mb = kHuge * 4.0 * (1 << 20) / 1e6;
  std::printf("RSS growth over the attacks %.1f MB (bound %.0f MB)\n", rss_bad - rss_flood,
              huge_mb);
  EXPECT_LT(rss_bad - rss_flood, huge_mb);
  const learner::nn::Checkpoint net =
      learner::nn::ReadCheckpoint(run / "checkpoints" / "final.wnet");
  for (float w : net.params) ASSERT_TRUE(std::isfinite(w));
  EXPECT_EQ(l["final_eval"]["episodes"], 30);
  fs::remove_all(dir);
}

// The same rogue against a --secure run: without an identity of the run's CA it is not
// authenticated, so DDS-Security matches none of its endpoints. It finds nothing to write to
// (exit 3), and the learner and the workers see none of its samples: nothing rejected, nothing
// foreign, no impersonation, no weights refused.
TEST(Faults, UnderSecureEveryRogueSampleIsRefusedByDdsSecurity) {
  constexpr uint32_t kDomain = 191;
  const fs::path dir = TempDir("rogue-secure");
  const fs::path run = dir / "run";
  const pid_t launch = LaunchRogueTarget(dir, kDomain, {"--secure"});
  const transport::testing::KillOnExit stop_launch(launch);
  RogueTarget target;
  ASSERT_TRUE(AwaitRogueTarget(run, &target));
  const std::string &run_id = target.run_id, &obs_dim = target.obs_dim, &actions = target.actions;
  const RogueRun attack =
      RunRogue(dir, kDomain, run_id, obs_dim, actions,
               {"--count", "20", "--flood", "2000", "--wait-s", "15"}, "rogue-secure.out");
  EXPECT_EQ(attack.status, 3) << "the rogue found an endpoint of a secured run to write to";
  EXPECT_FALSE(attack.out.value("matched", true));
  ::kill(launch, SIGINT);
  EXPECT_EQ(WaitExit(launch), 0) << "see " << dir / "launch.out";
  const json t = ReadJson(run / "learner.json")["transport"];
  std::printf("%s\n", t.dump().c_str());
  EXPECT_EQ(t["rejected_total"], 0);
  EXPECT_EQ(t["foreign_run"], 0);
  EXPECT_EQ(t["impersonation"], 0);
  EXPECT_EQ(t["lost_batches"], 0);
  for (int i = 0; i < 2; ++i) {
    const WorkerEnd e = ReadWorkerEnd(run / "logs" / ("worker-" + std::to_string(i) + ".log"));
    ASSERT_TRUE(e.found) << i;
    EXPECT_EQ(e.refused, 0u) << i;
    EXPECT_GT(e.loaded, 0u) << i;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace wingman
