// Run-folder reading and the rendered report, on fixture run folders written by the test in the
// formats of the in-process trainer (learner/trainer.cpp) and the DDS launcher
// (transport/learner_service.cpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "report/figures.h"
#include "report/report.h"
#include "report/run_data.h"

namespace wingman::report {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

json EvalJson(int goal, int cb, int cm, int oom, int timeout, double mean_return) {
  const int n = goal + cb + cm + oom + timeout;
  return {{"episodes", n}, {"goal", goal}, {"collision_building", cb}, {"collision_master", cm},
          {"out_of_map", oom}, {"timeout", timeout}, {"success_rate", double(goal) / n},
          {"mean_return", mean_return}, {"min_separation", 1.25}, {"path_length_ratio", 1.08}};
}

// An in-process run: learner rows with q_taken rising (dqn faster: the overestimation), success
// rising to `final_success`, two periodic evaluations, and eval/held-out.json.
fs::path InprocRun(const fs::path& root, const std::string& algo, uint64_t seed, double q_gain,
                   double final_success, const json& held_out) {
  const fs::path dir = root / (algo + "-seed" + std::to_string(seed));
  Write(dir / "config.yaml", "seed: " + std::to_string(seed) + "\ntrain:\n  algo: " + algo +
                                 "\n  sync_every: 1\nexploration:\n  epsilon_decay: 0.0055\n");
  std::ofstream m(dir / "metrics.jsonl");
  for (int i = 1; i <= 10; ++i) {
    const double steps = 1000.0 * i, s = final_success * i / 10.0;
    m << json{{"type", "learner"}, {"env_steps", steps}, {"updates", 250 * i}, {"wall_s", 0.5 * i},
              {"train_success_rate", s}, {"env_steps_per_s", 2000.0}, {"updates_per_s", 500.0},
              {"train", {{"q_taken", q_gain * i}, {"epsilon", 1.0 - 0.09 * i}}}}
             .dump()
      << "\n";
    if (i == 5 || i == 10) {
      m << json{{"type", "eval"}, {"kind", "periodic"}, {"env_steps", steps}, {"wall_s", 0.5 * i},
                {"eval", {{"success_rate", s}, {"mean_return", 10.0 * i}}}}
               .dump()
        << "\n";
    }
  }
  Write(dir / "eval" / "held-out.json", held_out.dump(2));
  return dir;
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("wingman-report-test-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ReportTest, ReadsTheInprocessTrainerFormat) {
  const fs::path run = InprocRun(dir_, "ddqn", 3, 0.5, 0.95, EvalJson(900, 40, 30, 20, 10, 120.5));
  const RunData d = LoadRun(run);
  EXPECT_EQ(d.algo, "ddqn");
  EXPECT_EQ(d.seed, 3u);
  EXPECT_EQ(d.transport, "inproc");
  ASSERT_EQ(d.learner.size(), 10u);
  EXPECT_DOUBLE_EQ(*d.learner[3].q_taken, 2.0);
  ASSERT_EQ(d.evals.size(), 2u);
  ASSERT_TRUE(d.held_out.has_value());
  EXPECT_EQ(d.held_out->goal, 900);
  EXPECT_EQ(d.held_out_source, "eval/held-out.json");
  EXPECT_DOUBLE_EQ(d.total_env_steps, 10000.0);
  std::string source;
  const SeriesXY s = SuccessSeries(d, false, &source);
  EXPECT_EQ(source, "held-out evaluations");
  EXPECT_EQ(s.x, (std::vector<double>{5000, 10000}));
}

TEST_F(ReportTest, ReadsTheLauncherFormat) {
  const fs::path run = dir_ / "launch-run";
  Write(run / "config.yaml", "seed: 9\nlaunch:\n  algo: dueling\n");
  std::ofstream m(run / "metrics.jsonl");
  m << json{{"type", "learner"}, {"wall_s", 1.0}, {"env_steps", 500}, {"updates", 100},
            {"env_steps_per_s", 500.0}, {"updates_per_s", 100.0}, {"train_success_rate", 0.2},
            {"train", {{"q_taken", 3.5}}},
            {"inbox", {{"workers", json::array({{{"policy_lag", 2.0}}, {{"policy_lag", 4.0}}})}}}}
           .dump()
    << "\n";
  m << json{{"type", "eval"}, {"kind", "final"}, {"wall_s", 2.0}, {"env_steps", 900},
            {"eval", EvalJson(700, 100, 100, 50, 50, 40.0)}}
           .dump()
    << "\n";
  m << "{\"type\": \"learner\", \"env_st";  // a torn last line (a live run): ignored
  m.close();
  json summary = {{"algo", "dueling"}, {"workers", 3}, {"env_steps", 900}, {"updates", 180},
                  {"wall_s", 2.5}, {"time_to_success_s", {{"0.749", nullptr}, {"0.9", nullptr}}},
                  {"final_eval", EvalJson(700, 100, 100, 50, 50, 40.0)}};
  Write(run / "summary.json", summary.dump());
  const RunData d = LoadRun(run);
  EXPECT_EQ(d.algo, "dueling");
  EXPECT_EQ(d.transport, "dds");
  ASSERT_EQ(d.learner.size(), 1u);
  EXPECT_DOUBLE_EQ(*d.learner[0].q_taken, 3.5);
  EXPECT_DOUBLE_EQ(*d.learner[0].lag, 3.0);
  EXPECT_DOUBLE_EQ(*d.learner[0].success_rate, 0.2);
  ASSERT_TRUE(d.held_out);
  EXPECT_EQ(d.held_out->goal, 700);
  EXPECT_EQ(d.held_out_source, "summary.json final_eval");
  EXPECT_DOUBLE_EQ(d.total_wall_s, 2.5);
}

TEST_F(ReportTest, RejectsWhatIsNotARunFolder) {
  EXPECT_THROW(LoadRun(dir_ / "missing"), RunFormatError);
  fs::create_directories(dir_ / "empty");
  EXPECT_THROW(LoadRun(dir_ / "empty"), RunFormatError);
  Write(dir_ / "bad" / "metrics.jsonl", "{\"type\": \"learner\"}\nnot json\n{}\n");
  EXPECT_THROW(LoadRun(dir_ / "bad"), RunFormatError);
  Write(dir_ / "noeval" / "config.yaml", "seed: 1\n");
  Write(dir_ / "noeval" / "eval" / "held-out.json", "{\"episodes\": 10}");
  EXPECT_THROW(LoadRun(dir_ / "noeval"), RunFormatError);
}

TEST_F(ReportTest, GroupsSeedsAndUsesTheRightInterval) {
  std::vector<RunData> runs;
  runs.push_back(LoadRun(InprocRun(dir_, "dqn", 1, 1.0, 0.8, EvalJson(749, 150, 101, 0, 0, 50))));
  runs.push_back(LoadRun(InprocRun(dir_, "ddqn", 1, 0.5, 0.95, EvalJson(800, 100, 50, 30, 20, 90))));
  runs.push_back(LoadRun(InprocRun(dir_, "ddqn", 2, 0.5, 0.95, EvalJson(900, 50, 30, 10, 10, 95))));
  const std::vector<GroupRow> rows = BuildRows(runs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].key, "ddqn");  // best first
  EXPECT_EQ(rows[0].interval_kind, "t over 2 seeds");
  EXPECT_NEAR(rows[0].success->centre, 0.85, 1e-12);
  // t_{0.975,1} = 12.7062, s = 0.070711, half = 12.7062 * 0.070711 / sqrt(2) = 0.63531; the
  // interval 0.85 -+ 0.63531 is then cut to the rates' range [0, 1].
  EXPECT_NEAR(rows[0].success->lo, 0.85 - 0.63531, 1e-4);
  EXPECT_EQ(rows[0].success->hi, 1.0);
  EXPECT_EQ(rows[1].interval_kind, "Wilson over 1000 episodes");
  EXPECT_NEAR(rows[1].success->lo, 0.72121, 1e-5);
  EXPECT_NEAR(*rows[1].collision_rate, 0.251, 1e-12);
  EXPECT_NEAR(rows[0].outcome_mean[0], 850.0, 1e-12);
  EXPECT_DOUBLE_EQ(*rows[0].policy_lag, 0.0);  // sync_every 1
  ASSERT_TRUE(rows[0].steps_to_90.has_value());  // evaluations: 0.475 at 5000, 0.95 at 10000
  EXPECT_DOUBLE_EQ(*rows[0].steps_to_90, 10000.0);
  EXPECT_FALSE(rows[1].steps_to_90.has_value());
  const std::string reading = Reading(rows);
  EXPECT_NE(reading.find("**ddqn** has the highest"), std::string::npos);
  EXPECT_NE(reading.find("overlap, so this lead is not established"), std::string::npos);
  EXPECT_NE(reading.find("above it by 10.1 points"), std::string::npos);
}

// Writes compare.json as `wingman compare` does; returns the run folder.
fs::path Compared(const fs::path& run, const std::string& label, const std::string& transport, bool timed_out) {
  Write(run / "compare.json", json{{"label", label}, {"algo", label}, {"transport", transport},
                                   {"budget", 20000}, {"timed_out", timed_out}}
                                  .dump());
  return run;
}

TEST_F(ReportTest, OneLabelOnTwoTransportsGivesTwoRows) {
  std::vector<RunData> runs;
  runs.push_back(LoadRun(Compared(InprocRun(dir_ / "a", "ddqn", 1, 0.5, 0.95, EvalJson(900, 50, 30, 10, 10, 95)),
                                  "ddqn", "inproc", false)));
  runs.push_back(LoadRun(Compared(InprocRun(dir_ / "b", "ddqn", 1, 0.5, 0.95, EvalJson(600, 250, 100, 30, 20, 50)),
                                  "ddqn", "dds", false)));
  const std::vector<GroupRow> rows = BuildRows(runs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].key, "ddqn (inproc)");
  EXPECT_EQ(rows[0].transport, "inproc");
  EXPECT_NEAR(rows[0].success->centre, 0.9, 1e-12);
  EXPECT_EQ(rows[1].key, "ddqn (dds)");
  EXPECT_EQ(rows[1].transport, "dds");
  EXPECT_NEAR(rows[1].success->centre, 0.6, 1e-12);
}

TEST_F(ReportTest, TimedOutRunsAreARowOfTheirOwnAndNotRanked) {
  std::vector<RunData> runs;
  runs.push_back(LoadRun(Compared(InprocRun(dir_ / "a", "ppo", 1, 0.5, 0.8, EvalJson(800, 100, 50, 30, 20, 90)),
                                  "ppo", "dds", false)));
  // Stopped by compare (its launcher's summary says "signal"; compare.json says timed out) with a
  // better evaluation: it must neither raise the ppo row nor lead the ranking.
  const fs::path killed = Compared(InprocRun(dir_ / "b", "ppo", 2, 0.5, 0.9, EvalJson(990, 5, 5, 0, 0, 99)),
                                   "ppo", "dds", true);
  Write(killed / "summary.json", json{{"stop_reason", "signal"}, {"env_steps", 8000}}.dump());
  runs.push_back(LoadRun(killed));
  // Stopped by the learner's own wall-clock stop: summary.json stop_reason "time".
  const fs::path slow = InprocRun(dir_ / "c", "a3c", 1, 0.5, 0.5, EvalJson(500, 400, 100, 0, 0, 9));
  Write(slow / "summary.json", json{{"stop_reason", "time"}, {"env_steps", 4000}}.dump());
  runs.push_back(LoadRun(slow));
  EXPECT_TRUE(runs[1].timed_out);
  EXPECT_TRUE(runs[2].timed_out);
  EXPECT_FALSE(runs[0].timed_out);
  const std::vector<GroupRow> rows = BuildRows(runs);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].key, "ppo");
  EXPECT_EQ(rows[0].timed_out, 0);
  EXPECT_NEAR(rows[0].success->centre, 0.8, 1e-12);  // the complete run only
  EXPECT_EQ(rows[1].key, "ppo (timed out)");
  EXPECT_EQ(rows[1].timed_out, 1);
  EXPECT_DOUBLE_EQ(*rows[1].env_steps, 8000.0);
  EXPECT_DOUBLE_EQ(*rows[1].budget, 20000.0);
  EXPECT_EQ(rows[2].key, "a3c (timed out)");
  const std::string reading = Reading(rows);
  EXPECT_NE(reading.find("**ppo** has the highest"), std::string::npos) << reading;
  EXPECT_EQ(reading.find("It leads"), std::string::npos) << reading;  // nothing else is ranked
  EXPECT_NE(reading.find("**ppo (timed out)** (1 of 1 runs, 8k of 20k env steps, held-out 0.990)"),
            std::string::npos)
      << reading;
  EXPECT_NE(reading.find("**a3c (timed out)**"), std::string::npos) << reading;
}

TEST_F(ReportTest, SweepReadingGivesEachValuesLagAndUpdateStatistics) {
  std::vector<RunData> runs;
  const std::vector<std::pair<std::string, double>> arms = {{"none", 0.6}, {"vtrace", 0.8}};
  for (const auto& [value, success] : arms) {
    const int goal = static_cast<int>(1000 * success);
    const fs::path run = InprocRun(dir_ / value, "a3c", 1, 0.0, success, EvalJson(goal, 1000 - goal, 0, 0, 0, 50));
    Write(run / "compare.json", json{{"label", "a3c"}, {"algo", "a3c"}, {"transport", "dds"},
                                     {"sweep", {{"correction", value}}}}
                                    .dump());
    std::ofstream m(run / "metrics.jsonl", std::ios::app);
    for (double rho : {0.9, 0.7}) {  // the launcher's format: the trainer's numbers under "train"
      m << json{{"type", "learner"}, {"env_steps", 10000}, {"wall_s", 5.0},
                {"train", {{"lag", 4.0}, {"mean_rho", value == "vtrace" ? rho : 1.0}, {"approx_kl", 0.01},
                           {"explained_variance", 0.5}}}}
               .dump()
        << "\n";
    }
  }
  runs.push_back(LoadRun(dir_ / "none" / "a3c-seed1"));
  runs.push_back(LoadRun(dir_ / "vtrace" / "a3c-seed1"));
  const std::vector<GroupRow> rows = BuildRows(runs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].key, "a3c correction=vtrace");
  EXPECT_NEAR(rows[0].update_stats.at("mean_rho"), 0.8, 1e-12);
  EXPECT_NEAR(rows[1].update_stats.at("mean_rho"), 1.0, 1e-12);
  const std::string reading = Reading(rows);
  EXPECT_NE(reading.find("Sweep of correction for a3c (dds): **correction=vtrace**: success 0.800"),
            std::string::npos)
      << reading;
  EXPECT_NE(reading.find("policy lag 4.00 updates, approx. KL(mu||pi) 0.010, explained variance 0.500"),
            std::string::npos)
      << reading;
  EXPECT_NE(reading.find("correction=vtrace is ahead of correction=none by 20.0 points"), std::string::npos)
      << reading;
}

TEST_F(ReportTest, RendersEveryFigureAndTheTable) {
  if (GnuplotProgram().empty()) GTEST_SKIP() << "gnuplot-nox is not installed";
  std::vector<RunData> runs;
  runs.push_back(LoadRun(InprocRun(dir_, "dqn", 1, 1.0, 0.8, EvalJson(749, 150, 101, 0, 0, 50))));
  runs.push_back(LoadRun(InprocRun(dir_, "ddqn", 1, 0.5, 0.95, EvalJson(912, 40, 30, 10, 8, 90))));
  ReportOptions options;
  options.out_dir = dir_ / "report";
  options.command = "wingman report dqn-seed1 ddqn-seed1";
  const ReportResult r = WriteReport(runs, options);
  for (const char* f : {"curves_env_steps.svg", "curves_wall_time.svg", "q_dqn_ddqn.svg",
                        "reward_dqn_ddqn.svg", "outcomes.svg"}) {
    EXPECT_NE(std::find(r.figures.begin(), r.figures.end(), f), r.figures.end()) << f;
    const std::string svg = Slurp(options.out_dir / "figures" / f);
    EXPECT_NE(svg.find("<svg"), std::string::npos) << f;
    EXPECT_TRUE(fs::exists(fs::path(options.out_dir / "figures" / f).replace_extension(".gp"))) << f;
  }
  const std::string outcomes = Slurp(options.out_dir / "figures/outcomes.svg");
  EXPECT_NE(outcomes.find("thesis goal 749/1000"), std::string::npos);
  const std::string md = Slurp(options.out_dir / "summary.md");
  EXPECT_NE(md.find("| ddqn | 1 | inproc | 0.912 [0.893, 0.928] | Wilson over 1000 episodes | 0.070 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| dqn | 1 | inproc | 0.749 [0.721, 0.775] |"), std::string::npos);
  const std::string html = Slurp(options.out_dir / "index.html");
  EXPECT_NE(html.find("<table id=\"summary\">"), std::string::npos);
  EXPECT_EQ(html.find("<script src="), std::string::npos);  // self-contained
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_NE(html.find("data:image/svg+xml;base64,"), std::string::npos);
  const json j = json::parse(Slurp(options.out_dir / "report.json"));
  EXPECT_DOUBLE_EQ(j["rows"][0]["success"]["centre"].get<double>(), 0.912);
  // No sweep and no example flights in these fixtures: said, not drawn.
  EXPECT_TRUE(std::none_of(r.figures.begin(), r.figures.end(),
                           [](const std::string& f) { return f.rfind("sweep_", 0) == 0; }));
}

TEST_F(ReportTest, SweepRunsGetTheirOwnFigures) {
  if (GnuplotProgram().empty()) GTEST_SKIP() << "gnuplot-nox is not installed";
  std::vector<RunData> runs;
  for (const char* beta : {"0.005", "0.0057"}) {
    const fs::path run = InprocRun(dir_ / beta, "dqn", 1, 1.0, 0.8, EvalJson(700, 300, 0, 0, 0, 50));
    Write(run / "compare.json", json{{"label", "dqn"}, {"algo", "dqn"}, {"seed", 1},
                                     {"sweep", {{"epsilon_decay", beta}}}}.dump());
    runs.push_back(LoadRun(run));
  }
  ReportOptions options;
  options.out_dir = dir_ / "report";
  const ReportResult r = WriteReport(runs, options);
  EXPECT_EQ(r.rows.size(), 2u);
  for (const char* f : {"sweep_epsilon_decay_success.svg", "sweep_epsilon_decay_reward.svg",
                        "sweep_epsilon_decay_epsilon.svg"}) {
    EXPECT_NE(std::find(r.figures.begin(), r.figures.end(), f), r.figures.end()) << f;
  }
  EXPECT_NE(Slurp(options.out_dir / "figures/sweep_epsilon_decay_epsilon.svg").find("epsilon_decay=0.0057"),
            std::string::npos);
}

}  // namespace
}  // namespace wingman::report

namespace wingman::report {
namespace {

// summary.json test_tiers -> the generalisation table: one run gives the Wilson interval of its
// episodes, two seeds the t interval of their two rates; the avoider's rate is averaged.
TEST_F(ReportTest, GeneralisationTableFromTestTiers) {
  const auto tiers = [](int goal, double avoider) {
    return json::array({{{"tier", "T3"}, {"episodes", 1000}, {"goal", goal}, {"success_rate", goal / 1000.0},
                         {"baselines", {{"straight", 0.0}, {"avoider", avoider}}}}});
  };
  const fs::path a = InprocRun(dir_, "ddqn", 1, 0.5, 0.9, EvalJson(900, 40, 30, 20, 10, 100));
  const fs::path b = InprocRun(dir_, "ddqn", 2, 0.5, 0.9, EvalJson(900, 40, 30, 20, 10, 100));
  const fs::path c = InprocRun(dir_, "ppo", 1, 0.5, 0.9, EvalJson(900, 40, 30, 20, 10, 100));
  Write(a / "summary.json", json{{"test_tiers", tiers(900, 0.8)}}.dump());
  Write(b / "summary.json", json{{"test_tiers", tiers(940, 0.9)}}.dump());
  Write(c / "summary.json", json{{"test_tiers", tiers(950, 0.85)}}.dump());
  ReportOptions o;
  o.out_dir = dir_ / "report";
  const ReportResult r = WriteReport({LoadRun(a), LoadRun(b), LoadRun(c)}, o);
  const auto row = [&](const std::string& algo) -> const GroupRow& {
    return *std::find_if(r.rows.begin(), r.rows.end(), [&](const GroupRow& g) { return g.algo == algo; });
  };
  const TierCell& ddqn = row("ddqn").tiers.at("T3");
  EXPECT_EQ(ddqn.runs, 2);
  EXPECT_NEAR(ddqn.success.centre, 0.92, 1e-12);
  // t interval of {0.90, 0.94}: mean 0.92, s = 0.02 * sqrt(2), half = 12.706 * s / sqrt(2) = 0.2541,
  // its upper end clipped to 1.
  EXPECT_NEAR(ddqn.success.centre - ddqn.success.lo, 12.7062 * 0.02, 1e-4);
  EXPECT_DOUBLE_EQ(ddqn.success.hi, 1.0);
  EXPECT_NEAR(ddqn.avoider, 0.85, 1e-12);
  const TierCell& ppo = row("ppo").tiers.at("T3");
  const Interval w = WilsonInterval(950, 1000);
  EXPECT_NEAR(ppo.success.lo, w.lo, 1e-12);
  EXPECT_NEAR(ppo.success.hi, w.hi, 1e-12);
  const std::string md = Slurp(o.out_dir / "summary.md");
  EXPECT_NE(md.find("## Generalisation (test tiers)"), std::string::npos);
  EXPECT_NE(md.find("| T3 |"), std::string::npos);
  EXPECT_NE(Slurp(o.out_dir / "index.html").find("id=\"generalisation\""), std::string::npos);
  EXPECT_TRUE(fs::exists(o.out_dir / "figures" / "generalisation_t3.svg"));
  const json report = json::parse(Slurp(o.out_dir / "report.json"));
  bool found = false;
  for (const json& g : report["rows"]) found = found || g["tiers"].contains("T3");
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace wingman::report
