#include "launch/participant_ids.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>

namespace wingman::launch {
namespace {

constexpr uint32_t kPortBase = 7400;         // PB
constexpr uint32_t kDomainGain = 250;        // DG
constexpr uint32_t kParticipantGain = 2;     // PG
constexpr uint32_t kMetatrafficOffset = 10;  // d1
constexpr uint32_t kUserOffset = 11;         // d3
constexpr uint32_t kMaxPort = 65535;

bool UdpPortTaken(uint32_t port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  const bool bound = ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return !bound;
}

}  // namespace

RtpsPorts PortsOf(uint32_t domain, uint32_t participant_id) {
  const uint32_t base = kPortBase + kDomainGain * domain + kParticipantGain * participant_id;
  return {base + kMetatrafficOffset, base + kUserOffset};
}

uint32_t ParticipantIdCount(uint32_t domain) {
  // The largest p with PB + DG d + d3 + PG p <= 65535, plus one.
  return (kMaxPort - kPortBase - kUserOffset - kDomainGain * domain) / kParticipantGain + 1;
}

bool ParticipantIdInUse(uint32_t domain, uint32_t participant_id) {
  const RtpsPorts ports = PortsOf(domain, participant_id);
  for (const uint32_t port : {ports.metatraffic_unicast, ports.user_unicast}) {
    std::error_code ec;
    if (std::filesystem::exists("/dev/shm/fastrtps_port" + std::to_string(port), ec)) return true;
    if (UdpPortTaken(port)) return true;
  }
  return false;
}

ParticipantIds::ParticipantIds(uint32_t domain, const std::string& run_id, InUse in_use)
    : domain_(domain), count_(ParticipantIdCount(domain)), in_use_(std::move(in_use)) {
  next_ = static_cast<uint32_t>(std::hash<std::string>{}(run_id) % count_);
}

uint32_t ParticipantIds::NextId() {
  uint32_t id = next_++ % count_;
  for (uint32_t tries = 1; tries < count_ && in_use_(domain_, id); ++tries) id = next_++ % count_;
  return id;
}

std::vector<std::string> ParticipantIds::NextArgs() {
  return {"--set", "transport.participant_id=" + std::to_string(NextId())};
}

}  // namespace wingman::launch
