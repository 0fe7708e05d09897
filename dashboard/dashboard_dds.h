// The dashboard's passive DDS subscriber: it joins a run's domain, reads the episode summaries,
// worker heartbeats and learner metrics (never the transitions or weights, and it writes
// nothing), and feeds them to the Hub as plain messages. Its readers are BEST_EFFORT (QoS in
// dashboard/dashboard_qos.xml), so a slow or stopped dashboard never makes a worker's or the
// learner's reliable writer wait for an acknowledgement: training does not see it.
// This header includes no Fast DDS header.
#pragma once

#include <cstdint>
#include <memory>

#include "dashboard/dashboard_run.h"
#include "dashboard/hub.h"
#include "dashboard/recorder.h"
#include "dashboard/subscriber.h"
#include "transport/transport.h"

namespace wingman::dashboard {

// Throws std::runtime_error (from the transport's participant) if DDS cannot be set up.
// `recorder` (may be null) also gets every episode and heartbeat.
std::unique_ptr<DashboardSubscriber> MakeDdsDashboardSubscriber(
    const transport::TransportOptions& options, Hub& hub, RunRecorder* recorder);

// `wingman dashboard`'s subscription (DashboardRun::subscribe): MakeDdsDashboardSubscriber on
// the domain of `options`, logged.
SubscribeFn DdsSubscription(const transport::TransportOptions& options);

}  // namespace wingman::dashboard
