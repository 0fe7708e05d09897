// wingman_rogue: a hostile participant on a run's DDS domain (tests/reliability/fault_test.cpp,
// bench/rogue-flood). It uses the run's own topics, types and QoS profiles, in the run's
// partition (transport/participant_dds.h), so that its samples look exactly like a worker's or
// the learner's on the wire, and runs the attacks named in --attacks (default: all):
//   bad          --count samples of each bad kind, under worker id 900:
//                  nan_obs, inf_reward        non-finite values          -> rejected non_finite
//                  wrong_dim, short_obs       sizes that lie             -> rejected bad_shape
//                  huge                       4 MB of observations       -> rejected bad_shape
//                                             (min(--count, --huge) of them)
//                  action_high, action_negative                          -> rejected bad_action
//                  bad_worker                 worker id 2^30             -> rejected bad_worker
//                  forged_sequence            a gap of 10^12 batches     -> rejected
//                  forged_sequence foreign_run                another run id in the payload ->
//                  counted foreign_run
//   impersonate  for every real worker it hears (its heartbeats), --count samples of each:
//                  status_restart             a forged higher incarnation, 10^12 env steps
//                  status_max                 incarnation 2^64 - 1
//                  batch_sequence             its incarnation, sequence 10^12
//                  batch_incarnation          a forged incarnation, sequence 10^6
//                  episode                    an episode under its id
//                                             -> all counted impersonation, its counters untouched
//   weights      after one real weights sample (its architecture and size), the three kinds in
//                turn every 2 ms for --weights-s seconds (5), at least --count of each:
//                  weights_nan                version 10^9 + k, NaN parameters, the real mac
//                  weights_future             version 2 10^9 + k, zero parameters, no mac
//                  weights_forged_mac         version 3 10^9 + k, real parameters, a random mac
//                                             -> refused by every worker
//   flood        --flood well-formed samples of another run, as fast as the writer takes them
//                (or for --flood-s seconds), from a participant in that run's partition
//                (--flood-partition foreign, the default: what a second run on the domain does) or
//                in this run's partition with the other run id in the payload (run: what a run
//                without partitions would have to take and drop).
// Prints one JSON line: {"matched": b, "sent": {...}, "seconds": {...}, "workers": [...],
// "weights_seen": b, "write_timeouts": n}. Exit 0 when every sample was handed over, 1 when some
// were not by --give-up-s, 3 when no endpoint of the run matched within --wait-s (DDS-Security
// refused the rogue, or there is no run).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "transport/convert_dds.h"
#include "transport/participant_dds.h"
#include "wingmanPubSubTypes.h"

namespace {

namespace dds = eprosima::fastdds::dds;
namespace wt = wingman::transport;
using wingman::TransitionBatch;
using Clock = std::chrono::steady_clock;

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

// The run's topics on one participant: what a worker writes, what the learner writes, and
// readers for the heartbeats and weights the rogue learns from.
class RogueDds {
 public:
  RogueDds(const wt::TransportOptions& options, const std::string& partition)
      : participant_(options, options.worker_participant_profile, partition) {
    auto* transitions = participant_.MakeTopic(
        wt::kTransitionsTopic, dds::TypeSupport(new wingman::idl::TransitionBatchPubSubType()));
    auto* episodes = participant_.MakeTopic(
        wt::kEpisodesTopic, dds::TypeSupport(new wingman::idl::EpisodeSummaryPubSubType()));
    auto* status = participant_.MakeTopic(
        wt::kStatusTopic, dds::TypeSupport(new wingman::idl::WorkerStatusPubSubType()));
    auto* weights = participant_.MakeTopic(wt::kWeightsTopic,
                                           dds::TypeSupport(new wingman::idl::WeightsPubSubType()));
    transitions_ = participant_.MakeWriter(transitions, "wingman_transitions_writer");
    episodes_ = participant_.MakeWriter(episodes, "wingman_episodes_writer");
    status_ = participant_.MakeWriter(status, "wingman_status_writer");
    weights_ = participant_.MakeWriter(weights, "wingman_weights_writer");
    status_reader_ = participant_.MakeReader(status, "wingman_status_reader");
    weights_reader_ = participant_.MakeReader(weights, "wingman_weights_reader");
  }
  ~RogueDds() { transitions_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0)); }

  bool Matched() {
    dds::PublicationMatchedStatus s;
    return transitions_->get_publication_matched_status(s) == ReturnCode_t::RETCODE_OK &&
           s.current_count > 0;
  }
  bool Write(const TransitionBatch& b) {
    wt::ToIdl(b, &batch_);
    return transitions_->write(&batch_);
  }
  bool Write(const wingman::WorkerStatusMessage& m) {
    wingman::idl::WorkerStatus s;
    wt::ToIdl(m, &s);
    return status_->write(&s);
  }
  bool Write(const wingman::EpisodeSummaryMessage& m) {
    wingman::idl::EpisodeSummary s;
    wt::ToIdl(m, &s);
    return episodes_->write(&s);
  }
  bool Write(const wingman::WeightsMessage& m) {
    wingman::idl::Weights s;
    wt::ToIdl(m, &s);
    return weights_->write(&s);
  }
  // The real workers' ids and incarnations, from their heartbeats.
  void TakeStatuses(const std::string& run_id, std::map<uint32_t, uint64_t>* workers) {
    wingman::idl::WorkerStatus s;
    dds::SampleInfo info;
    while (status_reader_->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && s.run_id() == run_id && s.worker_id() < 900) {
        (*workers)[s.worker_id()] = s.incarnation();
      }
    }
  }
  bool TakeWeights(wingman::WeightsMessage* out) {
    wingman::idl::Weights s;
    dds::SampleInfo info;
    bool got = false;
    while (weights_reader_->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || s.version() >= 1000000000ull) continue;  // not its own
      wt::FromIdl(std::move(s), out);
      got = true;
    }
    return got;
  }

 private:
  wt::ParticipantDds participant_;
  dds::DataWriter* transitions_ = nullptr;
  dds::DataWriter* episodes_ = nullptr;
  dds::DataWriter* status_ = nullptr;
  dds::DataWriter* weights_ = nullptr;
  dds::DataReader* status_reader_ = nullptr;
  dds::DataReader* weights_reader_ = nullptr;
  wingman::idl::TransitionBatch batch_;
};

int Usage() {
  std::fprintf(stderr,
               "usage: wingman_rogue --domain D --run-id R --obs-dim N --actions A [--count K] "
               "[--attacks bad,impersonate,weights,flood] [--flood F] [--flood-s S] "
               "[--flood-partition foreign|run] [--huge H] [--wait-s W] [--weights-s S] "
               "[--give-up-s S] "
               "[--qos FILE]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  wt::TransportOptions options;
  options.worker_participant_profile = "wingman_shm";
  std::string run_id, attacks = "bad,impersonate,weights,flood", flood_partition = "foreign";
  uint32_t obs_dim = 0, actions = 0, count = 20, flood = 0, huge = 5, give_up_s = 600;
  double flood_s = 0, wait_s = 30, weights_s = 5;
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
    else if (k == "--attacks")
      attacks = v;
    else if (k == "--flood")
      flood = std::stoul(v);
    else if (k == "--flood-s")
      flood_s = std::stod(v);
    else if (k == "--flood-partition")
      flood_partition = v;
    else if (k == "--huge")
      huge = std::stoul(v);
    else if (k == "--wait-s")
      wait_s = std::stod(v);
    else if (k == "--weights-s")
      weights_s = std::stod(v);
    else if (k == "--give-up-s")
      give_up_s = std::stoul(v);
    else if (k == "--qos")
      options.qos_file = v;
    else
      return Usage();
  }
  if (run_id.empty() || obs_dim == 0 || actions == 0) return Usage();
  if (flood_partition != "foreign" && flood_partition != "run") return Usage();
  std::set<std::string> todo;
  {
    std::stringstream ss(attacks);
    for (std::string a; std::getline(ss, a, ',');) todo.insert(a);
  }
  nlohmann::json sent = nlohmann::json::object(), seconds = nlohmann::json::object();
  uint64_t timeouts = 0;
  bool all = true;
  const auto give_up = Clock::now() + std::chrono::seconds(give_up_s);
  auto done = [](nlohmann::json out) {
    std::printf("%s\n", out.dump().c_str());
    std::fflush(stdout);
  };

  RogueDds run(options, wt::RunPartition(run_id));
  const auto wait_until = Clock::now() + std::chrono::duration<double>(wait_s);
  while (!run.Matched() && Clock::now() < wait_until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!run.Matched()) {
    done({{"matched", false}, {"sent", sent}});
    std::fprintf(stderr, "wingman_rogue: no endpoint of run %s matched on domain %u\n",
                 run_id.c_str(), options.domain_id);
    return 3;
  }
  // The same back-pressure a worker lives with (transport/worker_loop.cpp): a write that times
  // out is retried, for as long as a worker would keep its samples, never dropped silently.
  auto hand_over = [&](const auto& sample, auto& writer) {
    bool ok = writer.Write(sample);
    while (!ok && Clock::now() < give_up) {
      ++timeouts;
      ok = writer.Write(sample);
    }
    all = all && ok;
    return ok;
  };
  auto timed = [&](const char* kind, const std::function<uint64_t()>& body) {
    const auto t0 = Clock::now();
    sent[kind] = sent.value(kind, uint64_t{0}) + body();
    seconds[kind] = std::chrono::duration<double>(Clock::now() - t0).count();
  };
  uint64_t sequence = 0;
  auto batches = [&](const char* kind, TransitionBatch b, uint32_t n, bool own_sequence = true) {
    timed(kind, [&] {
      uint64_t ok = 0;
      for (uint32_t k = 0; k < n; ++k) {
        if (own_sequence) b.sequence = sequence++;
        ok += hand_over(b, run);
      }
      return ok;
    });
  };

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  if (todo.count("bad")) {
    const uint32_t id = 900;  // not a real worker (they are 0 .. launch.workers - 1)
    TransitionBatch b = Valid(run_id, obs_dim, 16, id);
    b.obs[3] = nan;
    batches("nan_obs", b, count);
    b = Valid(run_id, obs_dim, 16, id);
    b.rewards[5] = inf;
    batches("inf_reward", b, count);
    batches("wrong_dim", Valid(run_id, obs_dim + 3, 16, id), count);
    b = Valid(run_id, obs_dim, 16, id);
    b.obs.resize(b.obs.size() - 1);
    batches("short_obs", b, count);
    b = Valid(run_id, obs_dim, 16, id);
    b.obs.assign(1 << 20, 0.25f);  // 4 MB that the declared shape does not account for
    batches("huge", b, std::min(count, huge));
    b = Valid(run_id, obs_dim, 16, id);
    b.actions[2] = static_cast<int32_t>(actions);
    batches("action_high", b, count);
    b = Valid(run_id, obs_dim, 16, id);
    b.actions[0] = -1;
    batches("action_negative", b, count);
    batches("bad_worker", Valid(run_id, obs_dim, 16, 1u << 30), count);
    // One valid batch so that id 900 has a sequence, then gaps no writer could leave.
    batches("valid_900", Valid(run_id, obs_dim, 16, id), 1);
    b = Valid(run_id, obs_dim, 16, id);
    timed("forged_sequence", [&] {
      uint64_t ok = 0;
      for (uint32_t k = 0; k < count; ++k) {
        b.sequence = 1000000000000ull * (k + 1);
        ok += hand_over(b, run);
      }
      return ok;
    });
    batches("foreign_run", Valid(run_id + "-forged", obs_dim, 16, id), count);
  }

  nlohmann::json workers = nlohmann::json::array();
  if (todo.count("impersonate")) {
    std::map<uint32_t, uint64_t> real;  // worker id -> incarnation, from their heartbeats
    const auto until = Clock::now() + std::chrono::seconds(5);
    while (Clock::now() < until) {
      run.TakeStatuses(run_id, &real);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    for (const auto& [id, incarnation] : real) {
      workers.push_back({{"id", id}, {"incarnation", incarnation}});
      wingman::WorkerStatusMessage st;
      st.run_id = run_id;
      st.worker_id = id;
      st.pid = 1;
      st.env_steps = 1000000000000ull;
      st.incarnation = incarnation + 1;
      timed("status_restart", [&] {
        uint64_t ok = 0;
        for (uint32_t k = 0; k < count; ++k) ok += hand_over(st, run);
        return ok;
      });
      st.incarnation = std::numeric_limits<uint64_t>::max();
      timed("status_max", [&] {
        uint64_t ok = 0;
        for (uint32_t k = 0; k < count; ++k) ok += hand_over(st, run);
        return ok;
      });
      TransitionBatch b = Valid(run_id, obs_dim, 16, id);
      b.incarnation = incarnation;
      timed("batch_sequence", [&] {
        uint64_t ok = 0;
        for (uint32_t k = 0; k < count; ++k) {
          b.sequence = 1000000000000ull + k;
          ok += hand_over(b, run);
        }
        return ok;
      });
      b.incarnation = incarnation + 1;
      timed("batch_incarnation", [&] {
        uint64_t ok = 0;
        for (uint32_t k = 0; k < count; ++k) {
          b.sequence = 1000000 + k;
          ok += hand_over(b, run);
        }
        return ok;
      });
      wingman::EpisodeSummaryMessage e;
      e.run_id = run_id;
      e.worker_id = id;
      e.outcome = "goal";
      e.scenario = "near-goal";
      e.env_steps = 1000000000000ull;
      timed("episode", [&] {
        uint64_t ok = 0;
        for (uint32_t k = 0; k < count; ++k) ok += hand_over(e, run);
        return ok;
      });
    }
  }

  bool weights_seen = false;
  if (todo.count("weights")) {
    wingman::WeightsMessage real;
    const auto until = Clock::now() + std::chrono::duration<double>(wait_s);
    while (!(weights_seen = run.TakeWeights(&real)) && Clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (weights_seen) {
      // The three kinds in turn for --weights-s seconds: a worker's weights reader keeps one
      // sample, and the learner's next version replaces a rogue one within milliseconds, so
      // the rogue keeps writing until the workers have met its weights.
      std::mt19937_64 rng(42);
      const char* kinds[] = {"weights_nan", "weights_future", "weights_forged_mac"};
      const auto t0 = Clock::now();
      const auto stop = t0 + std::chrono::duration<double>(weights_s);
      for (uint64_t k = 0; Clock::now() < stop || k < 3 * uint64_t{count}; ++k) {
        wingman::WeightsMessage w = real;
        switch (k % 3) {
          case 0:  // NaN, with the learner's own mac
            w.version = 1000000000ull + k;
            std::fill(w.params.begin(), w.params.end(), nan);
            break;
          case 1:  // a version from the future, unsigned, all zeros
            w.version = 2000000000ull + k;
            std::fill(w.params.begin(), w.params.end(), 0.0f);
            w.mac.clear();
            break;
          default:  // the learner's parameters, a forged mac
            w.version = 3000000000ull + k;
            w.mac.resize(32);
            for (auto& byte : w.mac) byte = static_cast<uint8_t>(rng());
        }
        const bool ok = hand_over(w, run);
        sent[kinds[k % 3]] = sent.value(kinds[k % 3], uint64_t{0}) + (ok ? 1 : 0);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      seconds["weights"] = std::chrono::duration<double>(Clock::now() - t0).count();
    }
  }

  if (todo.count("flood") && (flood > 0 || flood_s > 0)) {
    const std::string other = "not-" + run_id;
    TransitionBatch b = Valid(other, obs_dim, 64, 900);
    auto flood_from = [&](RogueDds& writer) {
      const auto end = Clock::now() + std::chrono::duration<double>(flood_s);
      timed("flood_foreign_run", [&] {
        uint64_t ok = 0;
        for (uint64_t k = 0; (flood == 0 || k < flood) && (flood_s <= 0 || Clock::now() < end);
             ++k) {
          b.sequence = k;
          ok += hand_over(b, writer);
        }
        return ok;
      });
    };
    if (flood_partition == "run") {
      flood_from(run);
    } else {
      RogueDds foreign(options, wt::RunPartition(other));
      flood_from(foreign);
    }
  }
  done({{"matched", true},
        {"sent", sent},
        {"seconds", seconds},
        {"workers", workers},
        {"weights_seen", weights_seen},
        {"write_timeouts", timeouts},
        {"all_handed_over", all}});
  // Let the learner acknowledge the tail before the participant goes away.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  return all ? 0 : 1;
}
