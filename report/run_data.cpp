#include "report/run_data.h"

#include "common/metrics_record.h"
#include "common/run_record.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace wingman::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::optional<double> Number(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}


json ReadJsonFile(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw RunFormatError("cannot read " + path.string());
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw RunFormatError(path.string() + ": not valid JSON: " + e.what());
  }
}


}  // namespace

const std::vector<std::string> kUpdateStats = {"approx_kl", "entropy", "explained_variance",
                                               "grad_norm", "mean_rho", "value_loss"};

namespace {

// The record's counters at the top level, the trainer's numbers under "train".
LearnerRow ParseLearner(const json& line) {
  LearnerRow r;
  r.env_steps = Number(line, "env_steps").value_or(0);
  r.wall_s = Number(line, "wall_s").value_or(0);
  r.updates = Number(line, "updates").value_or(0);
  r.episodes = Number(line, "episodes").value_or(0);
  r.success_rate = Number(line, "train_success_rate");
  r.steps_per_s = Number(line, "env_steps_per_s");
  r.updates_per_s = Number(line, "updates_per_s");
  const json train = line.contains("train") && line["train"].is_object() ? line["train"] : json::object();
  r.q_taken = Number(train, "q_taken");
  r.epsilon = Number(train, "epsilon");
  r.lag = Number(train, "lag");
  for (const std::string& k : kUpdateStats) {
    if (auto v = Number(train, k.c_str())) r.update_stats[k] = *v;
  }
  if (!r.lag && line.contains("inbox") && line["inbox"].contains("workers")) {
    double sum = 0;
    int n = 0;
    for (const json& w : line["inbox"]["workers"]) {
      if (auto l = Number(w, "policy_lag")) sum += *l, ++n;
    }
    if (n) r.lag = sum / n;
  }
  return r;
}

std::optional<EvalRow> ParseEval(const json& line) {
  if (!line.contains("eval") || !line["eval"].is_object()) return std::nullopt;
  const json& e = line["eval"];
  auto rate = Number(e, "success_rate");
  if (!rate) return std::nullopt;
  EvalRow r;
  r.env_steps = Number(line, "env_steps").value_or(0);
  r.wall_s = Number(line, "wall_s").value_or(0);
  r.success_rate = *rate;
  r.mean_return = Number(e, "mean_return");
  return r;
}

void ReadMetrics(const fs::path& path, RunData* run) {
  std::ifstream in(path);
  if (!in) return;
  std::string text;
  int line_no = 0;
  while (std::getline(in, text)) {
    ++line_no;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    json line;
    try {
      line = json::parse(text);
    } catch (const json::exception& e) {
      if (in.peek() == EOF) break;  // a half-written last line of a live run
      throw RunFormatError(path.string() + ":" + std::to_string(line_no) + ": not JSON: " + e.what());
    }
    if (!line.is_object()) {
      throw RunFormatError(path.string() + ":" + std::to_string(line_no) + ": not a JSON object");
    }
    const std::string kind = RecordKind(line);
    if (kind == kEvalRecord) {
      if (auto e = ParseEval(line)) run->evals.push_back(*e);
    } else if (kind == kLearnerRecord) {
      if (line.contains("env_steps")) run->learner.push_back(ParseLearner(line));
    }
  }
  auto by_steps = [](const auto& a, const auto& b) { return a.env_steps < b.env_steps; };
  std::stable_sort(run->learner.begin(), run->learner.end(), by_steps);
  std::stable_sort(run->evals.begin(), run->evals.end(), by_steps);
}

std::string YamlString(const YAML::Node& root, std::initializer_list<const char*> path) {
  YAML::Node node = YAML::Clone(root);
  for (const char* key : path) {
    if (!node.IsMap() || !node[key]) return "";
    node = node[key];
  }
  return node.IsScalar() ? node.Scalar() : "";
}

void ReadConfig(const fs::path& path, RunData* run) {
  if (!fs::exists(path)) return;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw RunFormatError(path.string() + ": not valid YAML: " + e.what());
  }
  const std::string seed = YamlString(root, {"seed"});
  if (!seed.empty()) run->seed = std::stoull(seed);
  for (auto keys : {std::vector<const char*>{"train", "algo"}, {"launch", "algo"}, {"algo"}}) {
    YAML::Node node = YAML::Clone(root);
    bool ok = true;
    for (const char* k : keys) {
      if (!node.IsMap() || !node[k]) { ok = false; break; }
      node = node[k];
    }
    if (ok && node.IsScalar()) { run->algo = node.Scalar(); break; }
  }
  const std::string sync = YamlString(root, {"train", "sync_every"});
  if (!sync.empty()) run->sync_every = std::stod(sync);
}

void ReadEvalSets(const fs::path& dir, RunData* run) {
  if (!fs::is_directory(dir)) return;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    run->eval_sets[entry.path().stem().string()] = ReadJsonFile(entry.path());
  }
}

}  // namespace

OutcomeTally OutcomeTally::FromJson(const json& j, const std::string& source) {
  OutcomeTally t;
  auto need = [&](const char* key) {
    auto v = Number(j, key);
    if (!v) throw RunFormatError(source + ": evaluation has no number '" + key + "'");
    return *v;
  };
  t.episodes = static_cast<int64_t>(need("episodes"));
  t.goal = static_cast<int64_t>(need("goal"));
  t.collision_building = static_cast<int64_t>(need("collision_building"));
  t.collision_master = static_cast<int64_t>(need("collision_master"));
  t.out_of_map = static_cast<int64_t>(need("out_of_map"));
  t.timeout = static_cast<int64_t>(need("timeout"));
  t.success_rate = need("success_rate");
  t.mean_return = need("mean_return");
  t.min_separation = Number(j, "min_separation");
  t.path_length_ratio = Number(j, "path_length_ratio");
  if (t.episodes < 1) throw RunFormatError(source + ": evaluation with no episodes");
  return t;
}

RunData LoadRun(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw RunFormatError("not a folder: " + dir.string());
  RunData run;
  run.dir = dir;
  run.name = fs::absolute(dir).lexically_normal().filename().string();
  if (run.name.empty()) run.name = fs::absolute(dir).parent_path().filename().string();
  const bool has_any = fs::exists(dir / "metrics.jsonl") || fs::exists(dir / "summary.json") ||
                       fs::exists(dir / "config.yaml");
  if (!has_any) {
    throw RunFormatError(dir.string() + " is not a run folder (no config.yaml, metrics.jsonl or summary.json)");
  }
  ReadConfig(dir / "config.yaml", &run);
  ReadMetrics(dir / "metrics.jsonl", &run);
  if (fs::exists(dir / "summary.json")) run.summary = ReadJsonFile(dir / "summary.json");
  ReadEvalSets(dir / "eval", &run);

  run.transport = "inproc";
  if (run.summary.is_object()) {
    if (run.summary.contains("workers")) run.transport = "dds";
    if (run.summary.contains("algo") && run.summary["algo"].is_string())
      run.algo = run.summary["algo"].get<std::string>();
    if (run.summary.contains("transport") && run.summary["transport"].is_string())
      run.transport = run.summary["transport"].get<std::string>();
  }
  if (run.summary.is_object() && run.summary.contains("stop_reason") && run.summary["stop_reason"].is_string())
    run.stop_reason = run.summary["stop_reason"].get<std::string>();
  run.timed_out = run.stop_reason == "time";
  if (fs::exists(dir / "compare.json")) {
    const json c = ReadJsonFile(dir / "compare.json");
    if (c.contains("timed_out") && c["timed_out"].is_boolean()) run.timed_out = run.timed_out || c["timed_out"].get<bool>();
    if (c.contains("budget") && c["budget"].is_number()) run.budget = c["budget"].get<double>();
    run.label = c.value("label", "");
    if (c.contains("algo")) run.algo = c["algo"].get<std::string>();
    if (c.contains("seed")) run.seed = c["seed"].get<uint64_t>();
    if (c.contains("transport")) run.transport = c["transport"].get<std::string>();
    run.preset = c.value("preset", "");
    if (c.contains("sweep") && c["sweep"].is_object()) {
      for (auto& [k, v] : c["sweep"].items()) run.sweep[k] = v.is_string() ? v.get<std::string>() : v.dump();
    }
  }
  if (run.algo.empty()) run.algo = "unknown";
  if (run.label.empty()) run.label = run.algo;

  // The held-out evaluation: the evaluator's file, else the launcher's final one, else the last.
  if (run.eval_sets.count("held-out")) {
    run.held_out = OutcomeTally::FromJson(run.eval_sets["held-out"], (dir / "eval/held-out.json").string());
    run.held_out_source = "eval/held-out.json";
  } else if (fs::exists(dir / "eval.json")) {
    run.held_out = OutcomeTally::FromJson(ReadJsonFile(dir / "eval.json"), (dir / "eval.json").string());
    run.held_out_source = "eval.json";
  } else if (run.summary.is_object() && run.summary.contains("final_eval") &&
             run.summary["final_eval"].is_object()) {
    run.held_out = OutcomeTally::FromJson(run.summary["final_eval"], (dir / "summary.json").string());
    run.held_out_source = "summary.json final_eval";
  }

  if (!run.learner.empty()) {
    run.total_env_steps = run.learner.back().env_steps;
    run.total_updates = run.learner.back().updates;
    run.total_wall_s = run.learner.back().wall_s;
  }
  if (run.summary.is_object()) {
    run.total_env_steps = run.summary.value("env_steps", run.total_env_steps);
    run.total_updates = run.summary.value("updates", run.total_updates);
    run.total_wall_s = run.summary.value("wall_s", run.total_wall_s);
  }
  return run;
}

SeriesXY SuccessSeries(const RunData& run, bool wall_time, std::string* source) {
  SeriesXY s;
  if (run.evals.size() >= 2) {
    if (source) *source = "held-out evaluations";
    for (const EvalRow& e : run.evals) {
      s.x.push_back(wall_time ? e.wall_s : e.env_steps);
      s.y.push_back(e.success_rate);
    }
  } else {
    if (source) *source = "training episodes (last 100)";
    for (const LearnerRow& r : run.learner) {
      if (!r.success_rate) continue;
      s.x.push_back(wall_time ? r.wall_s : r.env_steps);
      s.y.push_back(*r.success_rate);
    }
  }
  return s;
}

std::string GroupKey(const RunData& run) {
  std::string key = run.label;
  for (const auto& [k, v] : run.sweep) key += " " + k + "=" + v;
  return key;
}

}  // namespace wingman::report
