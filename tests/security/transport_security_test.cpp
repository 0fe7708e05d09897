// DDS-Security for the real transport, with no code change in it: deploy/multihost/site-profiles
// adds the learner identity to deploy/qos/wingman.xml, and the transport's own LearnerTransport
// (transport/learner_dds.cpp) made from that file
//   - gets the batches of a secured worker into its inbox and its weights to that worker;
//   - never counts a batch of a participant without credentials, even one with this run's id and a
//     valid shape, and never delivers it the weights.
// Also checks that make-credentials grants exactly the topic names the transport uses.
// Domain 206.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/security/dds_harness_dds.h"
#include "transport/participant_dds.h"
#include "transport/transport_dds.h"
#include "wingmanPubSubTypes.h"

namespace wingman::security_test {
namespace {

namespace fs = std::filesystem;

constexpr uint32_t kDomain = 206;
constexpr uint32_t kObsDim = 4;
constexpr uint32_t kActions = 5;
constexpr uint32_t kIntruderId = 666;
const std::string kRunId = "secure-run";

class TransportSecurity : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(WINGMAN_SECURITY_TEST_DIR) / ("transport-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    Run(std::string(WINGMAN_MAKE_CREDENTIALS) + " --out " + (dir_ / "credentials").string());
    Run(std::string(WINGMAN_SITE_PROFILES) + " --base " + WINGMAN_QOS_FILE + " --credentials " +
        (dir_ / "credentials").string() + " --role learner --out " + (dir_ / "learner.xml").string());
  }
  void TearDown() override { fs::remove_all(dir_); }

  static void Run(const std::string& cmd) {
    ASSERT_EQ(std::system((cmd + " >/dev/null").c_str()), 0) << cmd;
  }
  std::string Permissions() const {
    std::stringstream text;
    text << std::ifstream(dir_ / "credentials" / "permissions.xml").rdbuf();
    return text.str();
  }

  fs::path dir_;
};

idl::TransitionBatch ValidBatch(uint32_t worker_id, uint64_t seq) {
  idl::TransitionBatch b;
  b.run_id(kRunId);
  b.worker_id(worker_id);
  b.incarnation(1);
  b.sequence_number(seq);
  b.obs_dim(kObsDim);
  b.count(2);
  b.obs(std::vector<float>(2 * kObsDim, 0.5f));
  b.next_obs(std::vector<float>(2 * kObsDim, 0.25f));
  b.actions({1, 4});
  b.rewards({0.1f, -0.1f});
  b.terminal({0, 1});
  b.truncated({0, 0});
  return b;
}

TEST_F(TransportSecurity, CredentialsGrantTheTransportsTopics) {
  const std::string permissions = Permissions();
  for (const char* topic : {transport::kTransitionsTopic, transport::kWeightsTopic,
                            transport::kEpisodesTopic, transport::kStatusTopic,
                            transport::kMetricsTopic}) {
    EXPECT_NE(permissions.find(std::string("<topic>") + topic + "</topic>"), std::string::npos)
        << topic << " is not granted to anyone by make-credentials";
  }
  EXPECT_STREQ(kTransitionsTopic, transport::kTransitionsTopic);
  EXPECT_STREQ(kWeightsTopic, transport::kWeightsTopic);
  EXPECT_STREQ(kEpisodesTopic, transport::kEpisodesTopic);
  EXPECT_STREQ(kStatusTopic, transport::kStatusTopic);
  EXPECT_STREQ(kMetricsTopic, transport::kMetricsTopic);
}

TEST_F(TransportSecurity, SecuredLearnerTransportAcceptsOnlyAuthenticatedWorkers) {
  transport::TransportOptions options;
  options.domain_id = kDomain;
  options.qos_file = (dir_ / "learner.xml").string();
  options.participant_profile = "wingman_shm";
  constexpr int kBatches = 50;
  options.inbox_batches = kBatches;  // nothing drains the inbox here: room for every batch
  auto learner = transport::MakeDdsLearnerTransport(options, kRunId, {kObsDim, kActions, 4096});

  ParticipantOptions worker_o, intruder_o;
  worker_o.domain_id = intruder_o.domain_id = kDomain;
  // Both in the run's partition: what keeps the intruder out is DDS-Security, not the partition.
  worker_o.partition = intruder_o.partition = transport::RunPartition(kRunId);
  worker_o.credentials = (dir_ / "credentials").string();
  worker_o.role = "worker";
  Participant worker(worker_o);
  Participant intruder(intruder_o);
  using BatchWriter = Writer<idl::TransitionBatch, idl::TransitionBatchPubSubType>;
  using WeightsReader = Reader<idl::Weights, idl::WeightsPubSubType>;
  auto batches = BatchWriter::Create(worker, kTransitionsTopic);
  auto weights = WeightsReader::Create(worker, kWeightsTopic, {}, 1);
  auto forged = BatchWriter::Create(intruder, kTransitionsTopic);
  auto spy = WeightsReader::Create(intruder, kWeightsTopic, {}, 1);

  ASSERT_TRUE(WaitFor([&] { return batches->matched() == 1 && weights->matched() == 1; }, 15));
  for (int i = 1; i <= kBatches; ++i) {
    auto good = ValidBatch(1, i);
    ASSERT_TRUE(batches->Write(good));
    auto bad = ValidBatch(kIntruderId, i);
    forged->Write(bad);
    if (i % 10 == 0) {
      ASSERT_TRUE(learner->PublishWeights({kRunId, static_cast<uint64_t>(i), "test", {1, 2, 3}}));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(WaitFor([&] { return learner->inbox().Stats().batches == kBatches; }, 15));
  EXPECT_TRUE(WaitFor([&] { return weights->received() >= 1; }, 15));
  std::this_thread::sleep_for(std::chrono::seconds(1));  // time for anything else to arrive

  const transport::InboxStats stats = learner->inbox().Stats();
  EXPECT_EQ(stats.batches, uint64_t{kBatches});
  EXPECT_EQ(stats.rejected_total, 0u);
  const auto workers = learner->inbox().Workers();
  ASSERT_EQ(workers.size(), 1u);
  EXPECT_EQ(workers[0].worker_id, 1u);
  EXPECT_EQ(spy->received(), 0u);
  EXPECT_EQ(spy->matched(), 0);
  EXPECT_EQ(forged->matched(), 0);
}

}  // namespace
}  // namespace wingman::security_test
