// DDS participant ids for the processes of one launch, and the RTPS ports they imply.
//
// RTPS 2.2 (sec. 9.6.1.1) maps a domain id d and a participant id p to well-known UDP ports:
//   metatraffic unicast = PB + DG d + d1 + PG p,   user unicast = PB + DG d + d3 + PG p,
// with PB = 7400, DG = 250, PG = 2, d1 = 10, d3 = 11. Fast DDS names its shared-memory port
// segments after the same numbers (/dev/shm/fastrtps_port<N>).
//
// Every process the launcher starts, and every restart, gets an id that no earlier process of the
// launch had. A restart that took a SIGKILLed process's id would listen on its shared-memory port
// names; Fast DDS 2.9.1 then recreates that "zombie" port while the live peers keep writing into
// the old, unlinked segment, and the restarted process never hears from them. Other runs may share
// the domain, so the ids start at an offset drawn from the run id and skip any id whose ports
// another participant holds.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace wingman::launch {

struct RtpsPorts {
  uint32_t metatraffic_unicast = 0;
  uint32_t user_unicast = 0;
};
RtpsPorts PortsOf(uint32_t domain, uint32_t participant_id);

// How many participant ids have both unicast ports at or below 65535 on `domain`.
uint32_t ParticipantIdCount(uint32_t domain);

// True if another participant holds one of the id's ports: a shared-memory port segment in
// /dev/shm or a UDP port that cannot be bound.
bool ParticipantIdInUse(uint32_t domain, uint32_t participant_id);

class ParticipantIds {
 public:
  using InUse = std::function<bool(uint32_t domain, uint32_t participant_id)>;
  // `in_use` decides which ids are taken (default: ParticipantIdInUse).
  ParticipantIds(uint32_t domain, const std::string& run_id, InUse in_use = ParticipantIdInUse);

  // The next free id. Ids wrap only past the last one whose ports fit below 65535; if every id is
  // taken, the next one in turn.
  uint32_t NextId();
  // The same as the command-line arguments of a wingman process: --set transport.participant_id=ID.
  std::vector<std::string> NextArgs();

 private:
  const uint32_t domain_;
  const uint32_t count_;
  const InUse in_use_;
  uint32_t next_ = 0;
};

}  // namespace wingman::launch
