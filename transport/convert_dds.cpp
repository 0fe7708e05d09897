#include "transport/convert_dds.h"

#include <utility>

namespace wingman::transport {

void ToIdl(const TransitionBatch& in, idl::TransitionBatch* out) {
  out->run_id(in.run_id);
  out->worker_id(in.worker_id);
  out->incarnation(in.incarnation);
  out->sequence_number(in.sequence);
  out->policy_version(in.policy_version);
  out->obs_dim(in.obs_dim);
  out->count(in.count);
  out->obs(in.obs);
  out->next_obs(in.next_obs);
  out->actions(in.actions);
  out->rewards(in.rewards);
  out->terminal(in.terminal);
  out->truncated(in.truncated);
  out->steps(in.steps);
}

void FromIdl(idl::TransitionBatch&& in, TransitionBatch* out) {
  out->run_id = std::move(in.run_id());
  out->worker_id = in.worker_id();
  out->incarnation = in.incarnation();
  out->sequence = in.sequence_number();
  out->policy_version = in.policy_version();
  out->obs_dim = in.obs_dim();
  out->count = in.count();
  out->obs = std::move(in.obs());
  out->next_obs = std::move(in.next_obs());
  out->actions = std::move(in.actions());
  out->rewards = std::move(in.rewards());
  out->terminal = std::move(in.terminal());
  out->truncated = std::move(in.truncated());
  out->steps = std::move(in.steps());
}

void ToIdl(const RolloutSegment& in, idl::RolloutSegment* out) {
  out->run_id(in.run_id);
  out->worker_id(in.worker_id);
  out->incarnation(in.incarnation);
  out->sequence_number(in.sequence);
  out->policy_version(in.policy_version);
  out->obs_dim(in.obs_dim);
  out->steps(in.steps);
  out->envs(in.envs);
  out->obs(in.obs);
  out->actions(in.actions);
  out->actions_cont(in.actions_cont);
  out->rewards(in.rewards);
  out->terminal(in.terminal);
  out->truncated(in.truncated);
  out->behaviour_logp(in.behaviour_logp);
  out->values(in.values);
  out->bootstrap_obs(in.bootstrap_obs);
  out->initial_state(in.initial_state);
}

void FromIdl(idl::RolloutSegment&& in, RolloutSegment* out) {
  out->run_id = std::move(in.run_id());
  out->worker_id = in.worker_id();
  out->incarnation = in.incarnation();
  out->sequence = in.sequence_number();
  out->policy_version = in.policy_version();
  out->obs_dim = in.obs_dim();
  out->steps = in.steps();
  out->envs = in.envs();
  out->obs = std::move(in.obs());
  out->actions = std::move(in.actions());
  out->actions_cont = std::move(in.actions_cont());
  out->rewards = std::move(in.rewards());
  out->terminal = std::move(in.terminal());
  out->truncated = std::move(in.truncated());
  out->behaviour_logp = std::move(in.behaviour_logp());
  out->values = std::move(in.values());
  out->bootstrap_obs = std::move(in.bootstrap_obs());
  out->initial_state = std::move(in.initial_state());
}

void ToIdl(const WeightsMessage& in, idl::Weights* out) {
  out->run_id(in.run_id);
  out->version(in.version);
  out->architecture(in.architecture);
  out->params(in.params);
  out->mac(in.mac);
}

void FromIdl(idl::Weights&& in, WeightsMessage* out) {
  out->run_id = std::move(in.run_id());
  out->version = in.version();
  out->architecture = std::move(in.architecture());
  out->params = std::move(in.params());
  out->mac = std::move(in.mac());
}

void ToIdl(const EpisodeSummaryMessage& in, idl::EpisodeSummary* out) {
  out->run_id(in.run_id);
  out->worker_id(in.worker_id);
  out->policy_version(in.policy_version);
  out->env_steps(in.env_steps);
  out->scenario(in.scenario);
  out->outcome(in.outcome);
  out->episode_return(in.episode_return);
  out->length(in.length);
  out->min_separation(in.min_separation);
  out->path(in.path);
  out->planned_path(in.planned_path);
  out->master_path(in.master_path);
}

void FromIdl(idl::EpisodeSummary&& in, EpisodeSummaryMessage* out) {
  out->run_id = std::move(in.run_id());
  out->worker_id = in.worker_id();
  out->policy_version = in.policy_version();
  out->env_steps = in.env_steps();
  out->scenario = std::move(in.scenario());
  out->outcome = std::move(in.outcome());
  out->episode_return = in.episode_return();
  out->length = in.length();
  out->min_separation = in.min_separation();
  out->path = std::move(in.path());
  out->planned_path = std::move(in.planned_path());
  out->master_path = std::move(in.master_path());
}

void ToIdl(const WorkerStatusMessage& in, idl::WorkerStatus* out) {
  out->run_id(in.run_id);
  out->worker_id(in.worker_id);
  out->incarnation(in.incarnation);
  out->pid(in.pid);
  out->wall_time(in.wall_time);
  out->env_steps(in.env_steps);
  out->episodes(in.episodes);
  out->policy_version(in.policy_version);
  out->env_steps_per_s(in.env_steps_per_s);
  out->samples_sent(in.samples_sent);
  out->publish_failures(in.publish_failures);
  out->weights_rejected(in.weights_rejected);
}

void FromIdl(idl::WorkerStatus&& in, WorkerStatusMessage* out) {
  out->run_id = std::move(in.run_id());
  out->worker_id = in.worker_id();
  out->incarnation = in.incarnation();
  out->pid = in.pid();
  out->wall_time = in.wall_time();
  out->env_steps = in.env_steps();
  out->episodes = in.episodes();
  out->policy_version = in.policy_version();
  out->env_steps_per_s = in.env_steps_per_s();
  out->samples_sent = in.samples_sent();
  out->publish_failures = in.publish_failures();
  out->weights_rejected = in.weights_rejected();
}

void ToIdl(const LearnerMetricsMessage& in, idl::LearnerMetrics* out) {
  out->run_id(in.run_id);
  out->version(in.version);
  out->updates(in.updates);
  out->env_steps(in.env_steps);
  out->wall_time(in.wall_time);
  out->names(in.names);
  out->values(in.values);
}

void FromIdl(idl::LearnerMetrics&& in, LearnerMetricsMessage* out) {
  out->run_id = std::move(in.run_id());
  out->version = in.version();
  out->updates = in.updates();
  out->env_steps = in.env_steps();
  out->wall_time = in.wall_time();
  out->names = std::move(in.names());
  out->values = std::move(in.values());
}

}  // namespace wingman::transport
