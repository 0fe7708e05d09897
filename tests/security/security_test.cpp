// DDS-Security of a Wingman domain, measured with Fast DDS 2.9.1 (PKI-DH, Access-Permissions,
// AES-GCM-GMAC) on credentials made by deploy/security/make-credentials:
//   - a learner and a worker with valid identities exchange weights and transitions;
//   - a participant without credentials, or with an identity from another CA, neither receives
//     anything nor gets a sample into the learner;
//   - the permissions refuse a worker a writer on the weights topic (and a dashboard any writer);
//   - a tampered permissions document is refused at participant creation.
// Each test uses its own domain id (201..206) so parallel runs never cross.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/security/dds_harness_dds.h"
#include "wingmanPubSubTypes.h"

namespace wingman::security_test {
namespace {

namespace fs = std::filesystem;
using idl::TransitionBatch;
using idl::TransitionBatchPubSubType;
using idl::Weights;
using idl::WeightsPubSubType;
using idl::WorkerStatus;
using idl::WorkerStatusPubSubType;
using idl::LearnerMetrics;
using idl::LearnerMetricsPubSubType;

constexpr const char* kWeights = kWeightsTopic;
constexpr const char* kTransitions = kTransitionsTopic;
constexpr const char* kStatus = kStatusTopic;
constexpr const char* kMetrics = kMetricsTopic;

constexpr uint32_t kIntruderId = 666;
constexpr double kMatchTimeoutS = 15.0;
// How long the intruder is given to get in after the legitimate pair has matched.
constexpr double kIntrusionWindowS = 3.0;

class SecureDomain : public ::testing::Test {
 protected:
  // One CA "ours" and one foreign CA with the very same subject names and rules.
  static void SetUpTestSuite() {
    root_ = fs::path(WINGMAN_SECURITY_TEST_DIR) / ("credentials-" + std::to_string(getpid()));
    fs::remove_all(root_);
    for (const char* name : {"ours", "foreign"}) {
      const std::string cmd = std::string(WINGMAN_MAKE_CREDENTIALS) + " --out " +
                              (root_ / name).string() + " >/dev/null";
      ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static ParticipantOptions Secured(uint32_t domain, const std::string& role,
                                    const char* ca = "ours") {
    ParticipantOptions o;
    o.domain_id = domain;
    o.credentials = (root_ / ca).string();
    o.role = role;
    return o;
  }
  static ParticipantOptions Plain(uint32_t domain) {
    ParticipantOptions o;
    o.domain_id = domain;
    return o;
  }

  static fs::path root_;
};
fs::path SecureDomain::root_;

TransitionBatch Batch(uint32_t worker_id, uint64_t seq) {
  TransitionBatch b;
  b.run_id("security-test");
  b.worker_id(worker_id);
  b.sequence_number(seq);
  b.obs_dim(4);
  b.count(2);
  b.obs(std::vector<float>(8, 0.5f));
  b.next_obs(std::vector<float>(8, 0.25f));
  b.actions({1, 2});
  b.rewards({0.1f, -0.1f});
  b.terminal({0, 1});
  b.truncated({0, 0});
  return b;
}

Weights MakeWeights(uint64_t version) {
  Weights w;
  w.run_id("security-test");
  w.version(version);
  w.architecture("mlp-test");
  w.params(std::vector<float>(256, 0.125f));
  return w;
}

TEST(SecurityProperties, NamesThePluginsWithFileUris) {
  const fs::path dir = fs::path(WINGMAN_SECURITY_TEST_DIR) / ("props-" + std::to_string(getpid()));
  const std::string cmd = std::string(WINGMAN_MAKE_CREDENTIALS) + " --out " + dir.string() +
                          " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::map<std::string, std::string> props;
  for (auto& [k, v] : transport::SecurityProperties(dir, "worker")) props[k] = v;
  EXPECT_EQ(props.at("dds.sec.auth.plugin"), "builtin.PKI-DH");
  EXPECT_EQ(props.at("dds.sec.access.plugin"), "builtin.Access-Permissions");
  EXPECT_EQ(props.at("dds.sec.crypto.plugin"), "builtin.AES-GCM-GMAC");
  EXPECT_EQ(props.at("dds.sec.auth.builtin.PKI-DH.identity_certificate"),
            "file://" + (fs::absolute(dir) / "worker/cert.pem").lexically_normal().string());
  for (auto& [k, v] : props) {
    if (k.find("plugin") == std::string::npos) {
      EXPECT_EQ(v.rfind("file:///", 0), 0u) << k;
    }
  }
  EXPECT_THROW(transport::SecurityProperties(dir, "admin"), std::invalid_argument);
  EXPECT_THROW(transport::SecurityProperties(dir / "nowhere", "worker"), std::invalid_argument);
  fs::remove_all(dir);
}

TEST_F(SecureDomain, ValidIdentitiesExchangeWeightsAndTransitions) {
  Participant learner(Secured(201, "learner"));
  Participant worker(Secured(201, "worker"));
  auto weights_out = Writer<Weights, WeightsPubSubType>::Create(learner, kWeights);
  auto weights_in = Reader<Weights, WeightsPubSubType>::Create(worker, kWeights);
  auto batches_out = Writer<TransitionBatch, TransitionBatchPubSubType>::Create(worker, kTransitions);
  uint64_t checksum = 0;
  auto batches_in = Reader<TransitionBatch, TransitionBatchPubSubType>::Create(
      learner, kTransitions, [&](const TransitionBatch& b) { checksum += b.sequence_number(); });

  ASSERT_TRUE(WaitFor([&] { return weights_out->matched() == 1 && batches_out->matched() == 1; },
                      kMatchTimeoutS));
  EXPECT_GE(learner.authorized(), 1);
  constexpr int kSamples = 20;
  for (int i = 1; i <= kSamples; ++i) {
    Weights w = MakeWeights(i);
    ASSERT_TRUE(weights_out->Write(w));
    TransitionBatch b = Batch(1, i);
    ASSERT_TRUE(batches_out->Write(b));
  }
  EXPECT_TRUE(WaitFor([&] { return weights_in->received() == kSamples; }, kMatchTimeoutS));
  EXPECT_TRUE(WaitFor([&] { return batches_in->received() == kSamples; }, kMatchTimeoutS));
  EXPECT_EQ(checksum, uint64_t{kSamples * (kSamples + 1) / 2});
}

// The legitimate learner and worker talk while an intruder reads weights and writes transitions.
struct IntrusionOutcome {
  uint64_t weights_to_worker = 0;     // control: the secured path works meanwhile
  uint64_t weights_to_intruder = 0;   // must stay 0
  uint64_t intruder_batches_in_learner = 0;  // must stay 0
  uint64_t worker_batches_in_learner = 0;
  int intruder_reader_matched = 0;
  int intruder_writer_matched = 0;
  int learner_reader_matched = 0;  // must be exactly the one worker
};

IntrusionOutcome RunIntrusion(const ParticipantOptions& learner_o, const ParticipantOptions& worker_o,
                              const ParticipantOptions& intruder_o) {
  IntrusionOutcome out;
  Participant learner(learner_o);
  Participant worker(worker_o);
  Participant intruder(intruder_o);
  std::atomic<uint64_t> from_intruder{0}, from_worker{0};
  auto weights_out = Writer<Weights, WeightsPubSubType>::Create(learner, kWeights);
  auto batches_in = Reader<TransitionBatch, TransitionBatchPubSubType>::Create(
      learner, kTransitions, [&](const TransitionBatch& b) {
        (b.worker_id() == kIntruderId ? from_intruder : from_worker)++;
      });
  auto weights_in = Reader<Weights, WeightsPubSubType>::Create(worker, kWeights);
  auto batches_out = Writer<TransitionBatch, TransitionBatchPubSubType>::Create(worker, kTransitions);
  // The intruder's own participant has no permissions check (plain) or its own CA's (foreign).
  auto spy = Reader<Weights, WeightsPubSubType>::Create(intruder, kWeights);
  auto inject = Writer<TransitionBatch, TransitionBatchPubSubType>::Create(intruder, kTransitions);

  const bool matched = WaitFor(
      [&] { return weights_out->matched() >= 1 && batches_out->matched() >= 1; }, kMatchTimeoutS);
  EXPECT_TRUE(matched) << "the legitimate learner and worker never matched";
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::duration<double>(kIntrusionWindowS);
  for (uint64_t i = 1; std::chrono::steady_clock::now() < end; ++i) {
    Weights w = MakeWeights(i);
    weights_out->Write(w);
    TransitionBatch good = Batch(1, i);
    batches_out->Write(good);
    TransitionBatch bad = Batch(kIntruderId, i);
    inject->Write(bad);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  WaitFor([&] { return weights_in->received() > 0 && from_worker > 0; }, kMatchTimeoutS);
  out.weights_to_worker = weights_in->received();
  out.weights_to_intruder = spy->received();
  out.intruder_batches_in_learner = from_intruder;
  out.worker_batches_in_learner = from_worker;
  out.intruder_reader_matched = spy->matched();
  out.intruder_writer_matched = inject->matched();
  out.learner_reader_matched = batches_in->matched();
  return out;
}

TEST_F(SecureDomain, ParticipantWithoutCredentialsNeitherReceivesNorInjects) {
  const IntrusionOutcome o =
      RunIntrusion(Secured(202, "learner"), Secured(202, "worker"), Plain(202));
  EXPECT_GT(o.weights_to_worker, 0u);
  EXPECT_GT(o.worker_batches_in_learner, 0u);
  EXPECT_EQ(o.weights_to_intruder, 0u);
  EXPECT_EQ(o.intruder_batches_in_learner, 0u);
  EXPECT_EQ(o.intruder_reader_matched, 0);
  EXPECT_EQ(o.intruder_writer_matched, 0);
  EXPECT_EQ(o.learner_reader_matched, 1);
}

TEST_F(SecureDomain, IdentityFromAnotherCaNeitherReceivesNorInjects) {
  // Same subject names, same rules, valid documents: only the CA differs.
  const IntrusionOutcome o = RunIntrusion(Secured(203, "learner"), Secured(203, "worker"),
                                          Secured(203, "worker", "foreign"));
  EXPECT_GT(o.weights_to_worker, 0u);
  EXPECT_GT(o.worker_batches_in_learner, 0u);
  EXPECT_EQ(o.weights_to_intruder, 0u);
  EXPECT_EQ(o.intruder_batches_in_learner, 0u);
  EXPECT_EQ(o.intruder_reader_matched, 0);
  EXPECT_EQ(o.intruder_writer_matched, 0);
  EXPECT_EQ(o.learner_reader_matched, 1);
}

TEST_F(SecureDomain, PermissionsRefuseWritersOutsideTheRole) {
  Participant worker(Secured(204, "worker"));
  Participant dashboard(Secured(204, "dashboard"));
  Participant learner(Secured(204, "learner"));
  // Workers publish transitions and status, read weights; never publish weights.
  EXPECT_EQ((Writer<Weights, WeightsPubSubType>::TryCreate(worker, kWeights)), nullptr);
  EXPECT_NE((Writer<TransitionBatch, TransitionBatchPubSubType>::TryCreate(worker, kTransitions)),
            nullptr);
  EXPECT_NE((Reader<Weights, WeightsPubSubType>::TryCreate(worker, kWeights)), nullptr);
  EXPECT_EQ((Reader<TransitionBatch, TransitionBatchPubSubType>::TryCreate(worker, kTransitions)),
            nullptr);
  // Dashboards only read.
  EXPECT_EQ((Writer<WorkerStatus, WorkerStatusPubSubType>::TryCreate(dashboard, kStatus)), nullptr);
  EXPECT_EQ((Writer<Weights, WeightsPubSubType>::TryCreate(dashboard, kWeights)), nullptr);
  EXPECT_NE((Reader<LearnerMetrics, LearnerMetricsPubSubType>::TryCreate(dashboard, kMetrics)),
            nullptr);
  // The learner publishes weights and metrics, not transitions; no role may use another topic.
  EXPECT_NE((Writer<Weights, WeightsPubSubType>::TryCreate(learner, kWeights)), nullptr);
  EXPECT_EQ((Writer<TransitionBatch, TransitionBatchPubSubType>::TryCreate(learner, kTransitions)),
            nullptr);
  EXPECT_EQ((Writer<Weights, WeightsPubSubType>::TryCreate(learner, "wingman_weights_backdoor")),
            nullptr);
}

TEST_F(SecureDomain, TamperedPermissionsAreRefused) {
  // A worker host that grants itself the weights topic breaks the CA's signature.
  const fs::path forged = root_ / "forged";
  fs::copy(root_ / "ours", forged, fs::copy_options::recursive);
  std::stringstream text;
  text << std::ifstream(forged / "permissions.p7s").rdbuf();
  std::string doc = text.str();
  const std::string grant = "<subscribe><topics><topic>wingman/weights</topic>";
  const auto at = doc.find(grant);  // the worker's grant comes first
  ASSERT_NE(at, std::string::npos);
  doc.replace(at, grant.size(), "<publish><topics><topic>wingman/weights</topic></topics></publish>" + grant);
  std::ofstream(forged / "permissions.p7s") << doc;
  EXPECT_THROW(Participant(Secured(205, "worker", "forged")), std::runtime_error);
  EXPECT_NO_THROW(Participant(Secured(205, "worker", "ours")));
}

}  // namespace
}  // namespace wingman::security_test
