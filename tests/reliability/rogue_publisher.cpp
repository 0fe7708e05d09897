// wingman_rogue: a hostile participant on a run's DDS domain (tests/reliability/fault_test.cpp).
// It uses the workers' own DDS writer (transport/worker_dds.cpp), so its samples look exactly like
// a worker's on the wire, and publishes `--count` samples of each kind of bad input:
//   nan_obs, inf_reward   non-finite values                  -> rejected non_finite
//   wrong_dim, short_obs  obs_dim or array sizes that lie      -> rejected bad_shape
//   huge                  4 MB of observations, wrong shape    -> rejected bad_shape
//                         (min(--count, --huge) of them, --huge 5 by default)
//   action_high, action_negative  actions outside [0, A)        -> rejected bad_action
//   bad_worker            worker id beyond the learner's table -> rejected bad_worker
//   foreign_run           well-formed, another run id          -> ignored, counted foreign_run
// then `--flood` well-formed samples with another run id as fast as the writer takes them.
// Prints one JSON line: {"sent": {"kind": n, ...}, "seconds": {"kind": s, ...}, "write_timeouts": n}.
// Exit 0 when every sample was handed over before --give-up-s (600) seconds.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "transport/transport_dds.h"

namespace {

using wingman::TransitionBatch;

TransitionBatch Valid(const std::string& run_id, uint32_t obs_dim, uint32_t count, uint32_t id) {
  TransitionBatch b;
  b.run_id = run_id;
  b.worker_id = id;
  b.incarnation = 1;
  b.obs_dim = obs_dim;
  b.count = count;
  b.obs.assign(size_t{count} * obs_dim, 0.5f);
  b.next_obs.assign(size_t{count} * obs_dim, 0.5f);
  b.actions.assign(count, 0);
  b.rewards.assign(count, 1.0f);
  b.terminal.assign(count, 0);
  b.truncated.assign(count, 0);
  return b;
}

int Usage() {
  std::fprintf(stderr,
               "usage: wingman_rogue --domain D --run-id R --obs-dim N --actions A "
               "[--count K] [--flood F] [--huge H] [--give-up-s S] [--qos FILE]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  wingman::transport::TransportOptions options;
  options.worker_participant_profile = "wingman_shm";
  std::string run_id;
  uint32_t obs_dim = 0, actions = 0, count = 20, flood = 0, huge = 5, give_up_s = 600;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--domain")
      options.domain_id = std::stoul(v);
    else if (k == "--run-id")
      run_id = v;
    else if (k == "--obs-dim")
      obs_dim = std::stoul(v);
    else if (k == "--actions")
      actions = std::stoul(v);
    else if (k == "--count")
      count = std::stoul(v);
    else if (k == "--flood")
      flood = std::stoul(v);
    else if (k == "--huge")
      huge = std::stoul(v);
    else if (k == "--give-up-s")
      give_up_s = std::stoul(v);
    else if (k == "--qos")
      options.qos_file = v;
    else
      return Usage();
  }
  if (run_id.empty() || obs_dim == 0 || actions == 0) return Usage();
  auto transport = wingman::transport::MakeDdsWorkerTransport(options, run_id);
  // Wait until the learner's reader matched, so that nothing is written into the void.
  for (int i = 0; i < 600 && !transport->LearnerConnected(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!transport->LearnerConnected()) {
    std::fprintf(stderr, "wingman_rogue: no learner on domain %u\n", options.domain_id);
    return 1;
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const uint32_t id = 900;  // not a real worker (they are 0 .. launch.workers - 1)
  // An object from the start: value() on a null json throws (type_error 306), which aborted the
  // first run of the fault test with exit status 134 before its first count was kept.
  nlohmann::json sent = nlohmann::json::object();
  nlohmann::json seconds = nlohmann::json::object();
  uint64_t timeouts = 0;  // writes that timed out (max_blocking_time) and were retried
  bool all = true;
  uint64_t sequence = 0;
  // The same back-pressure a worker lives with (transport/worker_loop.cpp): a write that times out
  // is retried with the same sequence number, for as long as a worker would keep its samples
  // (--give-up-s; a learner short of CPU in a loaded CI run takes minutes), never dropped silently.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(give_up_s);
  auto publish = [&](const char* kind, TransitionBatch b, uint32_t n) {
    const auto t0 = std::chrono::steady_clock::now();
    for (uint32_t k = 0; k < n; ++k) {
      b.sequence = sequence++;
      bool ok = transport->PublishTransitions(b);
      while (!ok && std::chrono::steady_clock::now() < give_up) {
        ++timeouts;
        ok = transport->PublishTransitions(b);
      }
      all = all && ok;
      sent[kind] = sent.value(kind, 0) + (ok ? 1 : 0);
    }
    seconds[kind] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  TransitionBatch b = Valid(run_id, obs_dim, 16, id);
  b.obs[3] = nan;
  publish("nan_obs", b, count);
  b = Valid(run_id, obs_dim, 16, id);
  b.rewards[5] = inf;
  publish("inf_reward", b, count);
  b = Valid(run_id, obs_dim + 3, 16, id);
  publish("wrong_dim", b, count);
  b = Valid(run_id, obs_dim, 16, id);
  b.obs.resize(b.obs.size() - 1);
  publish("short_obs", b, count);
  b = Valid(run_id, obs_dim, 16, id);
  b.obs.assign(1 << 20, 0.25f);  // 4 MB that the declared shape does not account for
  publish("huge", b, std::min<uint32_t>(count, huge));
  b = Valid(run_id, obs_dim, 16, id);
  b.actions[2] = static_cast<int32_t>(actions);
  publish("action_high", b, count);
  b = Valid(run_id, obs_dim, 16, id);
  b.actions[0] = -1;
  publish("action_negative", b, count);
  b = Valid(run_id, obs_dim, 16, 1u << 30);
  publish("bad_worker", b, count);
  b = Valid(run_id + "-forged", obs_dim, 16, id);
  publish("foreign_run", b, count);
  publish("flood_foreign_run", Valid("not-" + run_id, obs_dim, 64, id), flood);
  std::printf("%s\n", nlohmann::json{{"sent", sent},
                                      {"seconds", seconds},
                                      {"write_timeouts", timeouts},
                                      {"all_handed_over", all}}
                          .dump()
                          .c_str());
  std::fflush(stdout);
  // Let the learner acknowledge the tail before the participant goes away.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  return all ? 0 : 1;
}
