// Participant ids and their RTPS ports (RTPS 2.2, sec. 9.6.1.1), checked against hand-computed
// values: PB = 7400, DG = 250, PG = 2, d1 = 10, d3 = 11.
#include "launch/participant_ids.h"

#include <gtest/gtest.h>

#include <functional>
#include <set>

namespace wingman::launch {
namespace {

TEST(RtpsPorts, FollowTheWellKnownPortFormula) {
  EXPECT_EQ(PortsOf(0, 0).metatraffic_unicast, 7410u);
  EXPECT_EQ(PortsOf(0, 0).user_unicast, 7411u);
  // 7400 + 250 * 2 + 10 + 2 * 5
  EXPECT_EQ(PortsOf(2, 5).metatraffic_unicast, 7920u);
  EXPECT_EQ(PortsOf(2, 5).user_unicast, 7921u);
}

TEST(RtpsPorts, EveryIdBelowTheCountFitsBelow65536AndTheNextDoesNot) {
  EXPECT_EQ(ParticipantIdCount(0), 29063u);  // (65535 - 7411) / 2 + 1
  EXPECT_EQ(ParticipantIdCount(232), 63u);   // (65535 - 7411 - 58000) / 2 + 1
  for (const uint32_t domain : {0u, 1u, 7u, 100u, 181u, 232u}) {
    const uint32_t count = ParticipantIdCount(domain);
    EXPECT_LE(PortsOf(domain, count - 1).user_unicast, 65535u) << domain;
    EXPECT_GT(PortsOf(domain, count).user_unicast, 65535u) << domain;
  }
}

uint32_t FirstId(uint32_t domain, const std::string& run_id) {
  return static_cast<uint32_t>(std::hash<std::string>{}(run_id) % ParticipantIdCount(domain));
}

TEST(ParticipantIds, StartAtAnOffsetOfTheRunIdAndWrapAtTheCount) {
  const uint32_t domain = 232, count = ParticipantIdCount(domain);
  ParticipantIds ids(domain, "run-1", [](uint32_t, uint32_t) { return false; });
  const uint32_t first = FirstId(domain, "run-1");
  for (uint32_t k = 0; k < count + 5; ++k) EXPECT_EQ(ids.NextId(), (first + k) % count) << k;
}

TEST(ParticipantIds, SkipIdsInUse) {
  const uint32_t domain = 232;
  std::set<uint32_t> asked_domains;
  ParticipantIds ids(domain, "run-2", [&](uint32_t d, uint32_t id) {
    asked_domains.insert(d);
    return id % 2 == 0;
  });
  std::set<uint32_t> seen;
  for (int k = 0; k < 20; ++k) {
    const uint32_t id = ids.NextId();
    EXPECT_EQ(id % 2, 1u);
    EXPECT_TRUE(seen.insert(id).second) << id << " given twice";
  }
  EXPECT_EQ(asked_domains, std::set<uint32_t>{domain});
}

TEST(ParticipantIds, GiveTheNextIdInTurnWhenEveryIdIsTaken) {
  const uint32_t domain = 232, count = ParticipantIdCount(domain);
  ParticipantIds ids(domain, "run-3", [](uint32_t, uint32_t) { return true; });
  const uint32_t first = FirstId(domain, "run-3");
  // count - 1 ids looked at and refused, the last one looked at is given.
  EXPECT_EQ(ids.NextId(), (first + count - 1) % count);
}

TEST(ParticipantIds, AsCommandLineArguments) {
  ParticipantIds ids(0, "run-4", [](uint32_t, uint32_t) { return false; });
  EXPECT_EQ(ids.NextArgs(),
            (std::vector<std::string>{
                "--set", "transport.participant_id=" + std::to_string(FirstId(0, "run-4"))}));
}

}  // namespace
}  // namespace wingman::launch
