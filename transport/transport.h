// The transport between workers and the learner, free of DDS. Two implementations share these
// interfaces: the in-process one (threads, bounded queues; inproc_transport.h) for debugging and
// fast tests, and the DDS one (*_dds.h) for real runs. Only the wiring differs (Sample Factory).
//
// Worker side: publish TransitionBatch (or RolloutSegment) / EpisodeSummary / WorkerStatus, poll the latest Weights.
// Learner side: received samples go through a LearnerInbox (validation, per-worker bookkeeping,
// a bounded queue the training loop drains); the learner publishes versioned Weights and metrics.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/messages.h"
#include "transport/learner_inbox.h"

namespace wingman::transport {

// Participant ids above this would put a participant's ports past 65535 on some domain (the
// highest port is 7400 + 250 domain + 11 + 2 id); ParticipantDds checks the exact bound.
inline constexpr int32_t kMaxParticipantId = 29000;

struct TransportOptions {
  std::string kind = "dds";  // dds | inproc
  uint32_t domain_id = 17;   // DDS domain of the run; tests use their own
  std::string qos_file;      // empty: $FASTRTPS_DEFAULT_PROFILES_FILE, else deploy/qos/wingman.xml
  std::string participant_profile = "wingman_shm";  // the learner (and dashboards)
  std::string worker_participant_profile = "wingman_shm_worker";
  uint32_t batch_transitions = 256;  // transitions per TransitionBatch sample (see the QoS file)
  uint32_t inbox_batches = 16;      // learner's bounded queue (batches): small = low policy lag
  double heartbeat_s = 0.25;        // worker status period
  double lost_after_s = 2.0;        // a worker silent this long is marked lost
  // A worker whose transitions or segments have not arrived for this many lost_after_s of the
  // learner's waiting is stalled, even while its heartbeats go on (learner_inbox.h); `wingman
  // launch` restarts it. 0: never. 10 x 2 s: far above the data gaps of a loaded machine (a few
  // seconds), and a stalled PPO run loses 20 s, not the rest of its budget.
  double stalled_after_lost = 10;
  // The DDS participant id (it fixes the participant's UDP and shared-memory port numbers); -1:
  // Fast DDS takes the lowest free one. `wingman launch` gives every process it starts, and every
  // restart, an id of its own: a restarted process that took a SIGKILLed one's id would listen on
  // the dead one's shared-memory port names, and Fast DDS 2.9.1 recreates such a "zombie" port
  // while its peers still write into the old, unlinked segment (they never reach the new process).
  int32_t participant_id = -1;
  // The learner writes its weights from a thread of its own (see learner_dds.cpp).
  bool weights_async = true;

  // The learner's liveness judgement of its workers (learner_inbox.h).
  Liveness WorkerLiveness() const { return {lost_after_s, stalled_after_lost * lost_after_s, {}}; }

  template <class V>
  void Visit(V& v) {
    v.Choice("kind", kind, "transport between workers and learner", {"dds", "inproc"});
    v.Field("domain_id", domain_id, "DDS domain id of the run", 0, 232);
    v.Field(
        "qos_file", qos_file,
        "Fast DDS XML profiles (empty: $FASTRTPS_DEFAULT_PROFILES_FILE or deploy/qos/wingman.xml)");
    v.Choice("participant_profile", participant_profile,
             "participant profile of deploy/qos/wingman.xml: shared memory on one host, UDP "
             "unicast or a Discovery Server client across hosts",
             {"wingman_shm", "wingman_udp", "wingman_discovery_client"});
    v.Choice("worker_participant_profile", worker_participant_profile,
             "participant profile of the workers (wingman_shm_worker: a smaller shared-memory "
             "segment, since a worker only sends transitions)",
             {"wingman_shm_worker", "wingman_shm", "wingman_udp", "wingman_discovery_client"});
    v.Field("batch_transitions", batch_transitions, "transitions per DDS sample", 1, 4096);
    v.Field("inbox_batches", inbox_batches, "learner inbox capacity in batches (back-pressure)", 1,
            1 << 20);
    v.Field("heartbeat_s", heartbeat_s, "worker status (heartbeat) period, seconds", 0.01, 60);
    v.Field("lost_after_s", lost_after_s, "a worker silent this long is lost, seconds", 0.05, 600);
    v.Field("stalled_after_lost", stalled_after_lost,
            "a worker whose transitions or segments have not arrived for this many lost_after_s "
            "while the learner waits for data is stalled, even when its heartbeats go on; "
            "wingman launch restarts it (0: never)",
            0.0, 10000.0);
    v.Field("participant_id", participant_id,
            "DDS participant id (-1: the lowest free one; wingman launch sets a new one for every "
            "process it starts, so that no restart reuses a dead process's shared-memory ports)",
            -1, kMaxParticipantId);
    v.Field("weights_async", weights_async,
            "the learner writes its weights from a thread of its own (on the DDS threads' CPUs, "
            "see launch.learner_cpus), not from the training thread; a version not yet written "
            "when the next comes is replaced by it");
  }
};

class WorkerTransport {
 public:
  virtual ~WorkerTransport() = default;
  // Each publish may block for back-pressure (bounded by the QoS max_blocking_time); false when the
  // sample could not be handed over (the caller counts it as a publish failure).
  virtual bool PublishTransitions(const TransitionBatch& batch) = 0;
  virtual bool PublishSegment(const RolloutSegment& segment) = 0;  // on-policy workers
  virtual bool PublishEpisode(const EpisodeSummaryMessage& episode) = 0;
  virtual bool PublishStatus(const WorkerStatusMessage& status) = 0;
  // If weights of this run newer than `have_version` arrived, moves the newest into *out.
  virtual bool PollWeights(uint64_t have_version, WeightsMessage* out) = 0;
  // Weights samples ignored because they belong to another run.
  virtual uint64_t foreign_weights() const = 0;
  // Weights samples of this run refused: not finite, or not from the run's learner
  // (transport/weights_auth.h).
  virtual uint64_t refused_weights() const { return 0; }
  // True when a learner is there to receive transitions (over DDS: the transitions writer has
  // matched a reader). Samples written before would be lost, so the worker loop waits for it.
  virtual bool LearnerConnected() = 0;
};

class LearnerTransport {
 public:
  virtual ~LearnerTransport() = default;
  virtual LearnerInbox& inbox() = 0;
  // May return before the weights are written (DDS with transport.weights_async): then true once
  // they are handed over, and a newer version may replace one not yet written.
  virtual bool PublishWeights(const WeightsMessage& weights) = 0;
  virtual bool PublishMetrics(const LearnerMetricsMessage& metrics) = 0;
};

// How a worker or learner process makes its transport (e.g. over DDS, transport/transport_dds.h),
// so that the processes' code does not depend on which.
using WorkerTransportFactory = std::function<std::unique_ptr<WorkerTransport>()>;
using LearnerTransportFactory = std::function<std::unique_ptr<LearnerTransport>(
    const std::string& run_id, const TransitionSpec& spec)>;

}  // namespace wingman::transport
