// `wingman export --csv` (common/metrics_csv.h) on hand-written metrics.jsonl files, against the
// CSV written out by hand. tensorboard_events_test.py checks it on a real run.
#include "common/metrics_csv.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace wingman {
namespace {

namespace fs = std::filesystem;

fs::path MakeRun(const std::string& name, const std::string& metrics) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "metrics.jsonl") << metrics;
  return dir;
}

TEST(MetricsCsv, OneRowPerRecordColumnsInOrderOfFirstAppearance) {
  const fs::path dir =
      MakeRun("wingman_csv_test",
              R"({"type": "learner", "env_steps": 100, "wall_s": 1.5, "loss": 0.25, "algo": "ddqn"}
{"type": "eval", "kind": "periodic", "env_steps": 200, "eval": {"success_rate": 0.5, "goal": 10}}
{"type": "learner", "env_steps": 300, "wall_s": 3, "loss": 1e-07, "flag": true, "list": [1, 2]}
{"type": "resume", "skipped": 2}
)");
  std::ostringstream out;
  const MetricsCsvSummary s = WriteMetricsCsv(dir, out);
  EXPECT_EQ(out.str(),
            "kind,env_steps,wall_s,loss,eval/goal,eval/success_rate,skipped\n"
            "learner,100,1.5,0.25,,,\n"
            "eval,200,,,10,0.5,\n"
            "learner,300,3,1e-07,,,\n"
            "resume,,,,,,2\n");
  EXPECT_EQ(s.rows, 4);
  EXPECT_EQ(s.malformed, 0);
  EXPECT_EQ(s.columns.size(), 7u);
}

TEST(MetricsCsv, MalformedLinesAreReportedWithFileAndLineSkippedAndCounted) {
  const fs::path dir = MakeRun("wingman_csv_bad_test",
                               "{\"type\": \"learner\", \"env_steps\": 1, \"loss\": 2}\n"
                               "\n"
                               "{\"type\": \"learner\", \"env_st\n"
                               "[1, 2]\n"
                               "{\"type\": \"learner\", \"env_steps\": 2, \"loss\": 3}\n");
  std::ostringstream out;
  const MetricsCsvSummary s = WriteMetricsCsv(dir, out);
  EXPECT_EQ(out.str(), "kind,env_steps,wall_s,loss\nlearner,1,,2\nlearner,2,,3\n");
  EXPECT_EQ(s.rows, 2);
  EXPECT_EQ(s.malformed, 2);
  ASSERT_EQ(s.problems.size(), 2u);
  const std::string file = (dir / "metrics.jsonl").string();
  EXPECT_EQ(s.problems[0].rfind(file + ":3: not JSON", 0), 0u) << s.problems[0];
  EXPECT_EQ(s.problems[1], file + ":4: not a JSON object (an array)");
}

TEST(MetricsCsv, QuotesKindsWithCommas) {
  const fs::path dir = MakeRun("wingman_csv_quote_test", "{\"type\": \"a,\\\"b\\\"\", \"x\": 1}\n");
  std::ostringstream out;
  WriteMetricsCsv(dir, out);
  EXPECT_EQ(out.str(), "kind,env_steps,wall_s,x\n\"a,\"\"b\"\"\",,,1\n");
}

TEST(MetricsCsv, MissingRunFolderOrMetricsFileIsAnError) {
  std::ostringstream out;
  const fs::path missing = fs::temp_directory_path() / "wingman_csv_no_such_run";
  fs::remove_all(missing);
  try {
    WriteMetricsCsv(missing, out);
    FAIL() << "no error for a missing folder";
  } catch (const MetricsFileError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  fs::create_directories(missing);
  EXPECT_THROW(WriteMetricsCsv(missing, out), MetricsFileError);
  EXPECT_EQ(out.str(), "");
}

}  // namespace
}  // namespace wingman
