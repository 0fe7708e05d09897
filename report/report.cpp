#include "report/report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/run_dir.h"
#include "report/figures.h"

namespace wingman::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::vector<std::string> kOutcomes = {"goal", "collision_building", "collision_master",
                                            "out_of_map", "timeout"};

std::vector<double> OutcomeVector(const OutcomeTally& t) {
  return {double(t.goal), double(t.collision_building), double(t.collision_master),
          double(t.out_of_map), double(t.timeout)};
}

std::optional<double> Mean(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}

std::string Fixed(double v, int digits) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}







struct Group {
  std::string key;
  std::vector<const RunData*> runs;
};

// By GroupKey, transport and completion. The transport is named in the key only where one label
// ran on both; timed-out runs always get their own row.
std::vector<Group> GroupRuns(const std::vector<RunData>& runs) {
  std::map<std::string, std::set<std::string>> transports;
  for (const RunData& r : runs) transports[GroupKey(r)].insert(r.transport);
  std::vector<Group> groups;
  for (const RunData& r : runs) {
    const std::string base = GroupKey(r);
    const std::string key = base + (transports[base].size() > 1 ? " (" + r.transport + ")" : "") +
                            (r.timed_out ? " (timed out)" : "");
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.key == key; });
    if (it == groups.end()) groups.push_back({key, {&r}});
    else it->runs.push_back(&r);
  }
  return groups;
}

// The group's test tiers (summary.json test_tiers of each run).
std::map<std::string, TierCell> TierCells(const Group& g) {
  std::map<std::string, std::vector<double>> rates, avoider;
  std::map<std::string, std::pair<int64_t, int64_t>> counts;  // goal, episodes (one run)
  for (const RunData* r : g.runs) {
    if (!r->summary.is_object() || !r->summary.contains("test_tiers") || !r->summary["test_tiers"].is_array()) continue;
    for (const json& t : r->summary["test_tiers"]) {
      if (!t.is_object() || !t.contains("tier") || !t.contains("success_rate")) continue;
      const std::string name = t["tier"].get<std::string>();
      rates[name].push_back(t["success_rate"].get<double>());
      avoider[name].push_back(t.contains("baselines") ? t["baselines"].value("avoider", 0.0) : 0.0);
      counts[name] = {t.value("goal", int64_t{0}), t.value("episodes", int64_t{0})};
    }
  }
  std::map<std::string, TierCell> cells;
  for (const auto& [name, v] : rates) {
    TierCell c;
    c.runs = static_cast<int>(v.size());
    const auto [goal, n] = counts[name];
    c.success = v.size() == 1 && n > 0 ? WilsonInterval(goal, n) : RateInterval(v);
    double sum = 0;
    for (double a : avoider[name]) sum += a;
    c.avoider = sum / static_cast<double>(avoider[name].size());
    cells[name] = c;
  }
  return cells;
}

GroupRow MakeRow(const Group& g) {
  GroupRow row;
  row.key = g.key;
  row.tiers = TierCells(g);
  const RunData& first = *g.runs.front();
  row.label = first.label;
  row.algo = first.algo;
  row.transport = first.transport;
  row.preset = first.preset;
  std::vector<double> rates, collisions, returns, seps, ratios, steps90, secs90, sps, ups, lags;
  std::vector<std::vector<double>> outcomes;
  int64_t goals = 0, episodes = 0;
  std::vector<double> trained, asked;
  std::map<std::string, std::vector<double>> stats;  // per key: one mean per run
  row.sweep = first.sweep;
  for (const RunData* r : g.runs) {
    std::map<std::string, std::vector<double>> run_stats;
    for (const LearnerRow& l : r->learner) {
      for (const auto& [k, v] : l.update_stats) run_stats[k].push_back(v);
    }
    for (const auto& [k, v] : run_stats) stats[k].push_back(*Mean(v));
    row.runs.push_back(r->name);
    row.timed_out += r->timed_out ? 1 : 0;
    if (r->total_env_steps > 0) trained.push_back(r->total_env_steps);
    if (r->budget) asked.push_back(*r->budget);
    if (r->held_out) {
      const OutcomeTally& t = *r->held_out;
      rates.push_back(t.success_rate);
      collisions.push_back(double(t.collision_building + t.collision_master) / t.episodes);
      returns.push_back(t.mean_return);
      if (t.min_separation) seps.push_back(*t.min_separation);
      if (t.path_length_ratio) ratios.push_back(*t.path_length_ratio);
      outcomes.push_back(OutcomeVector(t));
      goals += t.goal;
      episodes += t.episodes;
      row.episodes = t.episodes;
    }
    std::string src;
    const SeriesXY by_steps = SuccessSeries(*r, false, &src);
    const SeriesXY by_wall = SuccessSeries(*r, true, nullptr);
    row.curve_source = src;
    auto s90 = FirstReach(by_steps.x, by_steps.y, 0.9);
    std::optional<double> t90 = FirstReach(by_wall.x, by_wall.y, 0.9);
    if (r->summary.is_object() && r->summary.contains("time_to_success_s") &&
        r->summary["time_to_success_s"].contains("0.9") && r->summary["time_to_success_s"]["0.9"].is_number()) {
      t90 = r->summary["time_to_success_s"]["0.9"].get<double>();
    }
    if (s90) steps90.push_back(*s90);
    if (t90) secs90.push_back(*t90);
    if (s90 || t90) ++row.reached_90;
    if (r->total_wall_s > 0) {
      sps.push_back(r->total_env_steps / r->total_wall_s);
      ups.push_back(r->total_updates / r->total_wall_s);
    }
    std::vector<double> run_lags;
    for (const LearnerRow& l : r->learner) {
      if (l.lag) run_lags.push_back(*l.lag);
    }
    if (auto m = Mean(run_lags)) {
      lags.push_back(*m);
      row.lag_note = "measured (mean over metrics windows)";
    } else if (r->transport == "inproc" && r->sync_every) {
      lags.push_back((*r->sync_every - 1) / 2.0);
      row.lag_note = "in-process: weights copied every " + Fixed(*r->sync_every, 0) + " updates";
    }
  }
  if (rates.size() == 1) {
    row.success = WilsonInterval(goals, episodes);
    row.interval_kind = "Wilson over " + std::to_string(episodes) + " episodes";
  } else if (rates.size() > 1) {
    row.success = RateInterval(rates);
    row.interval_kind = "t over " + std::to_string(rates.size()) + " seeds";
  }
  row.collision_rate = Mean(collisions);
  row.mean_return = Mean(returns);
  if (!seps.empty()) row.min_separation = *std::min_element(seps.begin(), seps.end());
  row.path_length_ratio = Mean(ratios);
  for (size_t k = 0; k < kOutcomes.size() && !outcomes.empty(); ++k) {
    std::vector<double> v;
    for (const auto& o : outcomes) v.push_back(o[k]);
    const Interval m = MeanInterval(v);
    row.outcome_mean.push_back(m.centre);
    row.outcome_half.push_back(m.hi - m.centre);
  }
  row.steps_to_90 = Mean(steps90);
  row.seconds_to_90 = Mean(secs90);
  row.env_steps_per_s = Mean(sps);
  row.updates_per_s = Mean(ups);
  row.policy_lag = Mean(lags);
  for (const auto& [k, v] : stats) row.update_stats[k] = *Mean(v);
  row.env_steps = Mean(trained);
  row.budget = Mean(asked);
  return row;
}

std::string Steps(double v) { return v >= 1e6 ? Fixed(v / 1e6, 2) + "M" : Fixed(v / 1e3, 0) + "k"; }

// "x (timed out) stopped at its wall-clock limit after N of B env steps; ..." ("" for none).
std::string TimedOutReading(const std::vector<const GroupRow*>& rows) {
  if (rows.empty()) return "";
  std::ostringstream os;
  os << "\nNot ranked, stopped at the wall-clock limit before their budget: ";
  for (size_t i = 0; i < rows.size(); ++i) {
    const GroupRow& r = *rows[i];
    os << (i ? "; " : "") << "**" << r.key << "** (" << r.timed_out << " of " << r.runs.size() << " runs";
    if (r.env_steps) os << ", " << Steps(*r.env_steps) << (r.budget ? " of " + Steps(*r.budget) : "") << " env steps";
    os << ", held-out " << (r.success ? FormatRate(r.success->centre) : std::string("not evaluated")) << ")";
  }
  os << ". Their success is that of the last checkpoint of an unfinished run.\n";
  return os.str();
}

// Per label swept over one key: each value's success, lag and update statistics, and the
// difference between the extreme values with whether their intervals overlap.
std::string SweepReading(const std::vector<const GroupRow*>& rated) {
  std::map<std::string, std::vector<const GroupRow*>> by_label;  // label + transport
  for (const GroupRow* r : rated) {
    if (r->sweep.size() == 1) by_label[r->label + " (" + r->transport + ")"].push_back(r);
  }
  // Not mean_rho: E_mu[pi/mu] = 1 whatever the gap between the policies, so its mean stays near 1;
  // the k3 estimate of KL(mu || pi) is the measure of how off-policy the applied segments were.
  static const std::vector<std::pair<std::string, std::string>> kNames = {
      {"approx_kl", "approx. KL(mu||pi)"},
      {"explained_variance", "explained variance"}, {"entropy", "entropy"},
      {"value_loss", "value loss"}, {"grad_norm", "gradient norm"}};
  std::ostringstream os;
  for (const auto& [label, rows] : by_label) {
    if (rows.size() < 2) continue;
    const std::string key = rows[0]->sweep.begin()->first;
    os << "\nSweep of " << key << " for " << label << ":";
    for (const GroupRow* r : rows) {
      os << " **" << key << "=" << r->sweep.begin()->second << "**: success "
         << FormatInterval(*r->success);
      if (r->policy_lag) os << ", policy lag " << Fixed(*r->policy_lag, 2) << " updates";
      for (const auto& [k, name] : kNames) {
        auto it = r->update_stats.find(k);
        if (it != r->update_stats.end()) os << ", " << name << " " << Fixed(it->second, 3);
      }
      if (r->updates_per_s) os << ", " << Fixed(*r->updates_per_s, 0) << " updates/s";
      os << ";";
    }
    const GroupRow& hi = *rows.front();  // rated is sorted best first
    const GroupRow& lo = *rows.back();
    os << " " << key << "=" << hi.sweep.begin()->second << " is ahead of " << key << "="
       << lo.sweep.begin()->second << " by " << Fixed(100 * (hi.success->centre - lo.success->centre), 1)
       << " points of success; "
       << (hi.success->lo <= lo.success->hi ? "the intervals overlap, so the sweep does not establish a difference."
                                             : "the intervals do not overlap.")
       << "\n";
  }
  return os.str();
}

}  // namespace

std::string FormatRate(double r) { return Fixed(r, 3); }

std::string FormatInterval(const Interval& i) {
  return FormatRate(i.centre) + " [" + FormatRate(i.lo) + ", " + FormatRate(i.hi) + "]";
}

json GroupRow::ToJson() const {
  json j = {{"key", key}, {"label", label}, {"algo", algo}, {"transport", transport},
            {"preset", preset}, {"runs", runs}, {"interval", interval_kind},
            {"episodes", episodes}, {"reached_90", reached_90}, {"curve_source", curve_source},
            {"lag_note", lag_note}};
  auto put = [&](const char* k, const std::optional<double>& v) { j[k] = v ? json(*v) : json(); };
  if (success) j["success"] = {{"centre", success->centre}, {"lo", success->lo}, {"hi", success->hi}, {"n", success->n}};
  put("collision_rate", collision_rate);
  put("mean_return", mean_return);
  put("min_separation", min_separation);
  put("path_length_ratio", path_length_ratio);
  put("steps_to_90", steps_to_90);
  put("seconds_to_90", seconds_to_90);
  put("env_steps_per_s", env_steps_per_s);
  put("updates_per_s", updates_per_s);
  put("policy_lag", policy_lag);
  put("env_steps", env_steps);
  put("budget", budget);
  j["timed_out"] = timed_out;
  j["sweep"] = sweep;
  j["update_stats"] = update_stats;
  j["outcome_mean"] = outcome_mean;
  j["tiers"] = json::object();
  for (const auto& [name, c] : tiers) {
    j["tiers"][name] = {{"success", c.success.centre}, {"lo", c.success.lo}, {"hi", c.success.hi},
                        {"avoider", c.avoider}, {"runs", c.runs}};
  }
  return j;
}

std::vector<GroupRow> BuildRows(const std::vector<RunData>& runs) {
  std::vector<GroupRow> rows;
  for (const Group& g : GroupRuns(runs)) rows.push_back(MakeRow(g));
  std::stable_sort(rows.begin(), rows.end(), [](const GroupRow& a, const GroupRow& b) {
    if ((a.timed_out > 0) != (b.timed_out > 0)) return b.timed_out > 0;  // unfinished rows last
    if (a.success.has_value() != b.success.has_value()) return a.success.has_value();
    return a.success && a.success->centre > b.success->centre;
  });
  return rows;
}

std::string Reading(const std::vector<GroupRow>& rows) {
  std::ostringstream os;
  std::vector<const GroupRow*> rated;
  std::vector<const GroupRow*> unfinished;
  for (const auto& r : rows) {
    if (r.timed_out > 0) unfinished.push_back(&r);
    else if (r.success) rated.push_back(&r);
  }
  const std::string timed_out = TimedOutReading(unfinished);
  if (rated.empty()) return "No complete run has a held-out evaluation, so no group can be ranked.\n" + timed_out;
  const GroupRow& best = *rated[0];
  const auto pts = [](double d) { return Fixed(100 * d, 1) + " points"; };
  os << "**" << best.key << "** has the highest held-out success rate, " << FormatInterval(*best.success)
     << " (" << best.interval_kind << ").";
  if (rated.size() > 1) {
    const GroupRow& second = *rated[1];
    const bool overlap = best.success->lo <= second.success->hi;
    os << " It leads **" << second.key << "** (" << FormatInterval(*second.success) << ") by "
       << pts(best.success->centre - second.success->centre) << "; "
       << (overlap ? "their 95 % intervals overlap, so this lead is not established by these runs."
                   : "their 95 % intervals do not overlap.");
    std::vector<std::string> overlapping;
    for (size_t i = 2; i < rated.size(); ++i) {
      if (rated[i]->success->hi >= best.success->lo) overlapping.push_back(rated[i]->key);
    }
    if (!overlapping.empty()) {
      os << " The intervals of ";
      for (size_t i = 0; i < overlapping.size(); ++i) os << (i ? ", " : "") << overlapping[i];
      os << " also reach the best one's.";
    }
    const GroupRow& worst = *rated.back();
    if (rated.size() > 2) {
      os << " The lowest is " << worst.key << " at " << FormatRate(worst.success->centre) << ".";
    }
  }
  os << "\n\nAgainst the thesis' 749 / 1000 (74.9 %): the best group is "
     << (best.success->centre >= kThesisSuccess ? "above" : "below") << " it by "
     << pts(std::abs(best.success->centre - kThesisSuccess)) << ", and its interval "
     << (best.success->lo > kThesisSuccess ? "lies entirely above 0.749."
         : best.success->hi < kThesisSuccess ? "lies entirely below 0.749." : "contains 0.749.");
  const GroupRow* thesis = nullptr;
  const GroupRow* same_algo = nullptr;
  for (const GroupRow* r : rated) {
    if (r->preset == "thesis" && !thesis) thesis = r;
  }
  if (thesis) {
    for (const GroupRow* r : rated) {
      if (r->preset != "thesis" && r->algo == thesis->algo && !same_algo) same_algo = r;
    }
    os << "\n\nThe thesis preset (" << thesis->key << ") reaches " << FormatInterval(*thesis->success);
    if (same_algo) {
      os << "; Wingman's defaults with the same algorithm (" << same_algo->key << ") reach "
         << FormatInterval(*same_algo->success) << ", a difference of "
         << pts(same_algo->success->centre - thesis->success->centre) << ".";
    } else {
      os << ".";
    }
  }
  os << "\n" << SweepReading(rated) << timed_out;
  return os.str();
}

}  // namespace wingman::report
