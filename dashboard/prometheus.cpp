#include "dashboard/prometheus.h"

#include <charconv>
#include <cmath>
#include <functional>
#include <set>
#include <stdexcept>

namespace wingman::dashboard {

bool IsValidMetricName(const std::string& name) {
  if (name.empty()) return false;
  for (size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':';
    if (!alpha && !(i > 0 && c >= '0' && c <= '9')) return false;
  }
  return true;
}

std::string SanitizeMetricName(const std::string& name) {
  std::string out = name.empty() ? "_" : name;
  for (size_t i = 0; i < out.size(); ++i) {
    const char c = out[i];
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':' ||
                    (i > 0 && c >= '0' && c <= '9');
    if (!ok) out[i] = '_';
  }
  return out;
}

std::string EscapeLabelValue(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out.push_back(c);
  }
  return out;
}

std::string FormatValue(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, res.ptr);
}

void PrometheusWriter::Family(const std::string& name, const std::string& type,
                              const std::string& help) {
  if (!IsValidMetricName(name)) throw std::invalid_argument("bad metric name '" + name + "'");
  if (type != "counter" && type != "gauge") {
    throw std::invalid_argument("metric type must be counter or gauge, got '" + type + "'");
  }
  std::string escaped;
  for (char c : help) {
    if (c == '\\') escaped += "\\\\";
    else if (c == '\n') escaped += "\\n";
    else escaped.push_back(c);
  }
  family_ = name;
  text_ += "# HELP " + name + " " + escaped + "\n# TYPE " + name + " " + type + "\n";
}

void PrometheusWriter::Sample(const Labels& labels, double value) {
  if (family_.empty()) throw std::logic_error("PrometheusWriter::Sample before Family");
  text_ += family_;
  if (!labels.empty()) {
    text_ += "{";
    for (size_t i = 0; i < labels.size(); ++i) {
      if (i) text_ += ",";
      text_.append(labels[i].first).append("=\"");
      text_.append(EscapeLabelValue(labels[i].second)).append("\"");
    }
    text_ += "}";
  }
  text_.append(" ").append(FormatValue(value)).append("\n");
}

namespace {

using Runs = std::map<std::string, RunModel>;

// A per-worker family: one sample per (run, worker) for which `get` returns a value.
void WorkerFamily(PrometheusWriter& w, const Runs& runs, const std::string& name,
                  const std::string& type, const std::string& help,
                  const std::function<std::optional<double>(const RunModel&, const WorkerRow&)>& get) {
  bool started = false;
  for (const auto& [id, run] : runs) {
    for (const auto& [wid, row] : run.workers()) {
      const auto v = get(run, row);
      if (!v) continue;
      if (!started) w.Family(name, type, help), started = true;
      w.Sample({{"run", id}, {"worker", std::to_string(wid)}}, *v);
    }
  }
}

bool Heard(const WorkerRow& row) { return row.last_seen != 0 || row.status.pid != 0; }

}  // namespace

std::string RenderRuns(const Runs& runs, double now) {
  PrometheusWriter w;
  w.Family("wingman_dashboard_runs", "gauge", "Runs this dashboard follows");
  w.Sample({}, static_cast<double>(runs.size()));
  if (runs.empty()) return w.text();

  w.Family("wingman_env_steps_total", "counter", "Environment steps of the run");
  for (const auto& [id, r] : runs) w.Sample({{"run", id}}, r.env_steps());
  w.Family("wingman_learner_version", "gauge", "Latest weights version of the learner");
  for (const auto& [id, r] : runs) w.Sample({{"run", id}}, static_cast<double>(r.learner_version()));
  w.Family("wingman_episodes_total", "counter", "Finished episodes");
  for (const auto& [id, r] : runs) w.Sample({{"run", id}}, static_cast<double>(r.episodes()));
  w.Family("wingman_episode_outcomes_total", "counter", "Finished episodes by outcome");
  for (const auto& [id, r] : runs) {
    for (const auto& [outcome, n] : r.outcome_counts()) {
      w.Sample({{"run", id}, {"outcome", outcome}}, static_cast<double>(n));
    }
  }
  w.Family("wingman_episode_return_mean", "gauge", "Rolling mean of the episode return");
  for (const auto& [id, r] : runs) w.Sample({{"run", id}}, r.return_mean());
  w.Family("wingman_episode_return_std", "gauge", "Rolling standard deviation of the return");
  for (const auto& [id, r] : runs) w.Sample({{"run", id}}, r.return_std());
  w.Family("wingman_outcome_rate", "gauge", "Rolling fraction of episodes by outcome class");
  for (const auto& [id, r] : runs) {
    for (const char* c : {"goal", "collision", "timeout", "out_of_map"}) {
      w.Sample({{"run", id}, {"outcome", c}}, r.rate(c));
    }
  }

  // Learner metrics, one family per name (wingman_learner_<name>), in a stable order.
  std::set<std::string> names;
  for (const auto& [id, r] : runs) {
    for (const auto& [name, v] : r.learner_latest()) names.insert(name);
  }
  for (const auto& name : names) {
    w.Family(std::string("wingman_learner_").append(SanitizeMetricName(name)), "gauge",
             "Learner metric '" + name + "' (latest value)");
    for (const auto& [id, r] : runs) {
      const auto it = r.learner_latest().find(name);
      if (it != r.learner_latest().end()) w.Sample({{"run", id}}, it->second);
    }
  }

  using Row = const WorkerRow&;
  using Run = const RunModel&;
  WorkerFamily(w, runs, "wingman_worker_up", "gauge", "1 if the worker's heartbeat is recent",
               [](Run r, Row row) -> std::optional<double> {
                 if (!Heard(row) || !r.live()) return std::nullopt;
                 return row.lost ? 0.0 : 1.0;
               });
  WorkerFamily(w, runs, "wingman_worker_heartbeat_age_seconds", "gauge",
               "Seconds since the worker's last heartbeat",
               [now](Run r, Row row) -> std::optional<double> {
                 if (!Heard(row) || !r.live()) return std::nullopt;
                 return now - row.last_seen;
               });
  WorkerFamily(w, runs, "wingman_worker_env_steps_total", "counter", "Env steps of the worker",
               [](Run, Row row) { return std::optional<double>(row.status.env_steps); });
  WorkerFamily(w, runs, "wingman_worker_episodes_total", "counter", "Episodes of the worker",
               [](Run, Row row) -> std::optional<double> {
                 if (!Heard(row)) return std::nullopt;
                 return static_cast<double>(row.status.episodes);
               });
  WorkerFamily(w, runs, "wingman_worker_env_steps_per_second", "gauge", "Env steps per second",
               [](Run, Row row) -> std::optional<double> {
                 if (!Heard(row)) return std::nullopt;
                 return row.env_steps_per_s;
               });
  WorkerFamily(w, runs, "wingman_worker_policy_version", "gauge", "Weights version it acts with",
               [](Run, Row row) -> std::optional<double> {
                 if (!Heard(row)) return std::nullopt;
                 return static_cast<double>(row.status.policy_version);
               });
  WorkerFamily(w, runs, "wingman_worker_policy_lag", "gauge",
               "Learner version minus the worker's policy version",
               [](Run, Row row) -> std::optional<double> {
                 if (!Heard(row)) return std::nullopt;
                 return static_cast<double>(row.policy_lag);
               });
  WorkerFamily(w, runs, "wingman_worker_samples_sent_total", "counter", "Samples published",
               [](Run, Row row) -> std::optional<double> {
                 if (!Heard(row)) return std::nullopt;
                 return static_cast<double>(row.status.samples_sent);
               });
  WorkerFamily(w, runs, "wingman_worker_publish_failures_total", "counter",
               "Publishes that timed out or failed",
               [](Run, Row row) -> std::optional<double> {
                 if (!Heard(row)) return std::nullopt;
                 return static_cast<double>(row.status.publish_failures);
               });
  WorkerFamily(w, runs, "wingman_worker_samples_lost_total", "counter",
               "Sample batches the learner saw missing (sequence gaps)",
               [](Run, Row row) { return row.samples_lost; });
  WorkerFamily(w, runs, "wingman_worker_samples_rejected_total", "counter",
               "Samples the learner rejected as invalid",
               [](Run, Row row) { return row.samples_rejected; });
  return w.text();
}

}  // namespace wingman::dashboard
