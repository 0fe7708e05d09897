// The report from REAL runs (label integration): every step is the `wingman` executable, as a
// user would run it, on the small scenario set of the learning tests (tests/learner/).
//
// ReportFromTwoRealRuns: `wingman train --algo ddqn` and `--algo ppo` (a few tens of thousands of
// env steps), `wingman eval --scenarios held-out --out RUN/eval --json` on each final
// checkpoint, then `wingman report RUN1 RUN2 --out DIR`. Checks that every figure is an SVG
// file listed in report.json and inlined in index.html, and that every number of the table
// (report.json, summary.md and index.html) equals the runs' evaluation files; the evaluator's
// counts must also equal the trainer's own final evaluation (eval.json). Then one evaluation
// file is changed and the report rendered again: its row must follow the file.
//
// CompareStopsARunAtItsWallClockLimit: a run with an unreachable budget is stopped at
// compare.run_timeout_s, evaluated from its newest checkpoint and reported as timed out.
//
// CompareOverDds: `wingman compare --algos dqn --seeds 2 --transport dds --preset thesis`, the
// thesis' protocol (the preset's compare section: each row once per conflict place) on two
// places and without its epsilon sweep (eight `wingman launch` runs of 2 worker processes over
// DDS, own domain id), its report, and a second compare that resumes (trains and evaluates
// nothing).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include "report/report.h"

namespace wingman::report {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int Wingman(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(WINGMAN_BINARY) + " " + args + " > '" + log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

// The small set of tests/learner/uav_learning_test.cpp (30 training scenarios, 30 held-out
// starts, ten per conflict place) and a small held-out map set.
const std::string kSmall =
    " --set scenarios.train_per_place=10 --set scenarios.held_out=30 --set scenarios.starts_per_setup=5"
    " --set scenarios.held_out_maps=[city:seed=1001] --set scenarios.held_out_map_per_place=4"
    " --set eval.episodes=30 --set scenarios.mode=library --set eval.set=held_out --set eval.tiers=[]";

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("wingman-" + name + "-" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  return dir;
}

const std::vector<std::string> kFixedFigures = {"curves_env_steps.svg", "curves_wall_time.svg",
                                                "q_dqn_ddqn.svg", "reward_dqn_ddqn.svg",
                                                "outcomes.svg"};

// Every figure of report.json exists as an SVG and is inlined in index.html; the fixed figures
// and one example flight per conflict place are among them.
void ExpectFigures(const fs::path& out, const json& report,
                   const std::vector<std::string>& places = {"near-start", "middle", "near-goal"}) {
  std::set<std::string> figures;
  for (const auto& f : report["figures"]) figures.insert(f.get<std::string>());
  const std::string html = Slurp(out / "index.html");
  const std::string md = Slurp(out / "summary.md");
  for (const std::string& f : figures) {
    const std::string svg = Slurp(out / "figures" / f);
    EXPECT_NE(svg.find("<svg"), std::string::npos) << f << " is not an SVG";
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << f << " is cut short";
    EXPECT_NE(html.find("<figure id=\"" + f + "\"><img alt=\"" + f + "\" src=\"data:image/svg+xml;base64,"),
              std::string::npos)
        << f << " is not inlined in index.html";
    EXPECT_NE(md.find("](figures/" + f + ")"), std::string::npos) << f << " is not linked in summary.md";
  }
  for (const std::string& f : kFixedFigures) EXPECT_TRUE(figures.count(f)) << f << " missing";
  for (const std::string& place : places) {
    int n = 0;
    for (const auto& f : figures) n += f.rfind("paths_", 0) == 0 && f.find(place) != std::string::npos;
    EXPECT_EQ(n, 1) << "example flight " << place;
  }
  EXPECT_EQ(html.find("http://"), std::string::npos) << "index.html must be offline";
  EXPECT_EQ(html.find("https://"), std::string::npos) << "index.html must be offline";
}

// The row of `label` in report.json, equal to the evaluation file `e`, and its cells as printed.
void ExpectRowEquals(const fs::path& out, const json& report, const std::string& label, const json& e) {
  const json* row = nullptr;
  for (const auto& r : report["rows"]) {
    if (r["label"] == label) row = &r;
  }
  ASSERT_NE(row, nullptr) << label;
  const int64_t n = e["episodes"].get<int64_t>();
  EXPECT_EQ((*row)["episodes"].get<int64_t>(), n);
  const Interval w = WilsonInterval(e["goal"].get<int64_t>(), n);
  EXPECT_DOUBLE_EQ((*row)["success"]["centre"].get<double>(), e["success_rate"].get<double>());
  EXPECT_DOUBLE_EQ((*row)["success"]["lo"].get<double>(), w.lo);
  EXPECT_DOUBLE_EQ((*row)["success"]["hi"].get<double>(), w.hi);
  const double collisions = e["collision_building"].get<double>() + e["collision_master"].get<double>();
  EXPECT_DOUBLE_EQ((*row)["collision_rate"].get<double>(), collisions / n);
  const char* outcomes[] = {"goal", "collision_building", "collision_master", "out_of_map", "timeout"};
  for (int k = 0; k < 5; ++k) {
    EXPECT_DOUBLE_EQ((*row)["outcome_mean"][k].get<double>(), e[outcomes[k]].get<double>()) << outcomes[k];
  }
  EXPECT_DOUBLE_EQ((*row)["mean_return"].get<double>(), e["mean_return"].get<double>());
  EXPECT_DOUBLE_EQ((*row)["min_separation"].get<double>(), e["min_separation"].get<double>());
  if (e["path_length_ratio"].is_number()) {
    EXPECT_DOUBLE_EQ((*row)["path_length_ratio"].get<double>(), e["path_length_ratio"].get<double>());
  }
  // The same numbers as printed in the Markdown and the HTML tables.
  const std::string md = Slurp(out / "summary.md"), html = Slurp(out / "index.html");
  const std::string cell = FormatInterval(w);
  EXPECT_NE(md.find("| " + label + " | 1 | inproc | " + cell + " | Wilson over " + std::to_string(n) +
                    " episodes | " + FormatRate(collisions / n) + " |"),
            std::string::npos)
      << md;
  EXPECT_NE(html.find("<tr><td>" + label + "</td><td>1</td><td>inproc</td><td>" + cell + "</td>"),
            std::string::npos);
}

TEST(ReportFromRealRuns, TableEqualsTheEvaluationFiles) {
  const fs::path dir = TempDir("report-real");
  const std::string runs = " --set run.dir='" + (dir / "runs").string() + "'";
  ASSERT_EQ(Wingman("train --algo ddqn --budget 30000 --set run.name=ddqn --set train.envs=16"
                " --set train.eval_every=6000" + runs + kSmall, dir / "ddqn.log"), 0)
      << Slurp(dir / "ddqn.log");
  ASSERT_EQ(Wingman("train --algo ppo --budget 40000 --set run.name=ppo --set train.envs=16"
                " --set train.eval_every=8000" + runs + kSmall, dir / "ppo.log"), 0)
      << Slurp(dir / "ppo.log");

  std::map<std::string, json> evals;
  for (const std::string algo : {"ddqn", "ppo"}) {
    const fs::path run = dir / "runs" / algo;
    ASSERT_EQ(Wingman("eval --checkpoint '" + (run / "checkpoints" / "final.wnet").string() +
                      "' --set held-out --json --out '" + (run / "eval").string() + "'",
                  dir / (algo + "-eval.json")), 0)
        << Slurp(dir / (algo + "-eval.json"));
    const json printed = json::parse(Slurp(dir / (algo + "-eval.json")));
    const json file = json::parse(Slurp(run / "eval" / "held-out.json"));
    const json trainer = json::parse(Slurp(run / "eval.json"));
    for (const char* k : {"episodes", "goal", "collision_building", "collision_master", "out_of_map",
                          "timeout", "success_rate", "mean_return", "min_separation"}) {
      EXPECT_EQ(printed[k], file[k]) << algo << " " << k;
      // The evaluator and the trainer fly the same 30 held-out starts with the same network.
      EXPECT_NEAR(file[k].get<double>(), trainer[k].get<double>(), 1e-4) << algo << " " << k;
    }
    EXPECT_EQ(file["episodes"].get<int64_t>(), 30);
    EXPECT_EQ(file["examples"].size(), 3u) << algo;
    evals[algo] = file;
  }

  const fs::path out = dir / "report";
  ASSERT_EQ(Wingman("report '" + (dir / "runs" / "ddqn").string() + "' '" + (dir / "runs" / "ppo").string() +
                    "' --out '" + out.string() + "'",
                dir / "report.log"), 0)
      << Slurp(dir / "report.log");
  const json report = json::parse(Slurp(out / "report.json"));
  ASSERT_EQ(report["rows"].size(), 2u);
  ExpectFigures(out, report);
  for (const auto& [algo, e] : evals) ExpectRowEquals(out, report, algo, e);
  EXPECT_NE(report["reading"].get<std::string>().find("74.9 %"), std::string::npos);

  // The table follows the files: change PPO's evaluation, render again, the row changes with it.
  json changed = evals["ppo"];
  const int64_t moved = changed["goal"].get<int64_t>() >= 2 ? -2 : 2;
  changed["goal"] = changed["goal"].get<int64_t>() + moved;
  changed["timeout"] = changed["timeout"].get<int64_t>() - moved;
  changed["success_rate"] = changed["goal"].get<double>() / changed["episodes"].get<double>();
  if (changed["timeout"].get<int64_t>() < 0) {
    changed["collision_building"] = changed["collision_building"].get<int64_t>() + changed["timeout"].get<int64_t>();
    changed["timeout"] = 0;
  }
  std::ofstream(dir / "runs" / "ppo" / "eval" / "held-out.json") << changed.dump(2);
  const fs::path again = dir / "again";
  ASSERT_EQ(Wingman("report '" + (dir / "runs").string() + "' --out '" + again.string() + "'", dir / "again.log"), 0)
      << Slurp(dir / "again.log");
  const json report2 = json::parse(Slurp(again / "report.json"));
  ExpectRowEquals(again, report2, "ppo", changed);
  ExpectRowEquals(again, report2, "ddqn", evals["ddqn"]);

  // Bad input: exit status 2 with the offending path.
  EXPECT_EQ(Wingman("report '" + (dir / "nothing-here").string() + "'", dir / "bad.log"), 2);
  EXPECT_NE(Slurp(dir / "bad.log").find("nothing-here"), std::string::npos);
  EXPECT_EQ(Wingman("eval --checkpoint '" + (dir / "runs" / "ppo" / "checkpoints" / "final.wnet").string() +
                    "' --set nowhere",
                dir / "bad2.log"), 2);
  EXPECT_NE(Slurp(dir / "bad2.log").find("'nowhere'"), std::string::npos);
  fs::remove_all(dir);
}

// A run that cannot reach its budget (10^9 env steps) within compare.run_timeout_s is stopped
// (in-process: compare stops its process group), evaluated from its newest checkpoint and shown
// as its own "(timed out)" row, left out of the ranking.
TEST(ReportFromRealRuns, CompareStopsARunAtItsWallClockLimit) {
  const fs::path dir = TempDir("compare-timeout");
  const fs::path out = dir / "report";
  const std::string cmd = "compare --algos ddqn --seeds 1 --budget 1000000000 --transport inproc"
                          " --out '" + out.string() + "' --set compare.run_timeout_s=20"
                          " --set compare.eval_every=5000 --set compare.eval_episodes=30" + kSmall;
  ASSERT_EQ(Wingman(cmd, dir / "compare.log"), 0) << Slurp(dir / "compare.log");
  const fs::path run = out / "runs" / "ddqn-seed1";
  const json meta = json::parse(Slurp(run / "compare.json"));
  EXPECT_TRUE(meta["timed_out"].get<bool>()) << meta.dump();
  EXPECT_EQ(meta["budget"].get<double>(), 1e9);
  EXPECT_EQ(meta["checkpoint"].get<std::string>().rfind("step-", 0), 0u) << meta.dump();
  const json e = json::parse(Slurp(run / "eval" / "held-out.json"));
  EXPECT_EQ(e["episodes"].get<int64_t>(), 30);
  const json report = json::parse(Slurp(out / "report.json"));
  ASSERT_EQ(report["rows"].size(), 1u);
  const json& row = report["rows"][0];
  EXPECT_EQ(row["key"], "ddqn (timed out)");
  EXPECT_EQ(row["timed_out"], 1);
  EXPECT_LT(row["env_steps"].get<double>(), 1e9);
  EXPECT_NEAR(row["success"]["centre"].get<double>(), e["success_rate"].get<double>(), 1e-12);
  const std::string reading = report["reading"].get<std::string>();
  EXPECT_NE(reading.find("No complete run"), std::string::npos) << reading;
  EXPECT_NE(reading.find("**ddqn (timed out)** (1 of 1 runs"), std::string::npos) << reading;
  fs::remove_all(dir);
}

TEST(ReportFromRealRuns, CompareOverDdsResumes) {
  const fs::path dir = TempDir("compare-dds");
  const fs::path out = dir / "report";
  const std::string cmd = "compare --algos dqn --seeds 2 --budget 8000 --workers 2 --transport dds"
                          " --preset thesis --set 'compare.sweep=\"\"'"
                          " --set 'scenarios.places=[near-start,middle]'"
                          " --out '" + out.string() + "' --set transport.domain_id=97"
                          " --set launch.eval_period_s=1 --set compare.eval_episodes=30"
                          " --set replay.n_step=1" + kSmall;  // DDS: one-step transitions
  ASSERT_EQ(Wingman(cmd, dir / "compare.log"), 0) << Slurp(dir / "compare.log");
  const json report = json::parse(Slurp(out / "report.json"));
  ASSERT_EQ(report["rows"].size(), 4u);  // dqn and thesis, each on two places
  std::set<std::string> labels;
  for (const auto& row : report["rows"]) {
    const std::string label = row["label"].get<std::string>();
    labels.insert(label);
    const std::string place = label.substr(label.find('-') + 1);
    EXPECT_EQ(row["transport"], "dds") << row["label"];
    EXPECT_EQ(row["runs"].size(), 2u);
    EXPECT_EQ(row["interval"], "t over 2 seeds");
    // Mean over the two seeds' evaluation files.
    double rate = 0;
    for (const auto& name : row["runs"]) {
      const fs::path run = out / "runs" / name.get<std::string>();
      const json e = json::parse(Slurp(run / "eval" / "held-out.json"));
      EXPECT_EQ(e["episodes"].get<int64_t>(), 30);
      rate += e["success_rate"].get<double>() / 2;
      const json summary = json::parse(Slurp(run / "summary.json"));
      EXPECT_GE(summary["env_steps"].get<double>(), 8000) << name;
      // The run trained and was tested on its place alone.
      EXPECT_NE(Slurp(run / "config.yaml").find("places: [" + place + "]"), std::string::npos) << name;
      EXPECT_EQ(e["by_place"].size(), 1u) << name;
      EXPECT_TRUE(e["by_place"].contains(place)) << name;
      EXPECT_EQ(summary["workers"].get<int>(), 2) << name;  // written by `wingman launch`
    }
    EXPECT_NEAR(row["success"]["centre"].get<double>(), rate, 1e-12) << row["label"];
    EXPECT_TRUE(row["env_steps_per_s"].is_number());
    EXPECT_TRUE(row["updates_per_s"].is_number());
    EXPECT_TRUE(row["policy_lag"].is_number()) << "measured by the DDS learner";
  }
  EXPECT_EQ(labels, (std::set<std::string>{"dqn-near-start", "dqn-middle", "thesis-near-start",
                                           "thesis-middle"}));
  const std::string thesis_config = Slurp(out / "runs" / "thesis-middle-seed1" / "config.yaml");
  EXPECT_NE(thesis_config.find("observation: thesis"), std::string::npos);
  EXPECT_NE(report["reading"].get<std::string>().find("The thesis preset"), std::string::npos);
  ExpectFigures(out, report, {"near-start", "middle"});  // one per place, from the groups apart

  // Resume: nothing is trained or evaluated again, the same table comes out.
  ASSERT_EQ(Wingman(cmd, dir / "again.log"), 0) << Slurp(dir / "again.log");
  const std::string again_log = Slurp(dir / "again.log");
  size_t skipped = 0;
  for (size_t at = again_log.find("already evaluated, skipped"); at != std::string::npos;
       at = again_log.find("already evaluated, skipped", at + 1)) {
    ++skipped;
  }
  EXPECT_EQ(skipped, 8u) << again_log;
  EXPECT_EQ(again_log.find("compare: training"), std::string::npos) << again_log;
  const json report2 = json::parse(Slurp(out / "report.json"));
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(report2["rows"][i]["success"], report["rows"][i]["success"]);
  EXPECT_EQ(Wingman("compare --algos nosuch --out '" + (dir / "x").string() + "'", dir / "bad.log"), 2);
  EXPECT_EQ(Wingman("compare --preset nosuch --out '" + (dir / "x").string() + "'", dir / "bad.log"), 2);
  EXPECT_NE(Slurp(dir / "bad.log").find("presets: thesis"), std::string::npos) << Slurp(dir / "bad.log");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace wingman::report
