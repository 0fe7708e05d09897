// A live subscription that feeds the hub (dashboard/hub.h) with the messages a run publishes;
// the DDS one is dashboard/dashboard_dds.h. It lasts as long as the object.
#pragma once

#include <cstdint>

namespace wingman::dashboard {

struct SubscriberStats {
  uint64_t episodes = 0, statuses = 0, metrics = 0;
};

class DashboardSubscriber {
 public:
  virtual ~DashboardSubscriber() = default;
  virtual SubscriberStats stats() const = 0;
};

}  // namespace wingman::dashboard
