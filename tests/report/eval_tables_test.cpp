// report/eval_tables.h: the tables `wingman eval` prints.
#include "report/eval_tables.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace wingman::report {
namespace {

template <class Print>
std::string Printed(Print print) {
  char* buf = nullptr;
  size_t size = 0;
  std::FILE* out = ::open_memstream(&buf, &size);
  print(out);
  std::fclose(out);
  std::string text(buf, size);
  std::free(buf);
  return text;
}

TEST(EvalTables, TheSetTableHasARowPerPlaceAndOverall) {
  const nlohmann::json j = {
      {"checkpoint", "best.wnet"}, {"episodes", 4}, {"set", "held-out"}, {"architecture", "mlp"},
      {"goal", 3}, {"timeout", 1}, {"success_rate", 0.75}, {"mean_return", 1.5},
      {"min_separation", 2.0}, {"mean_min_separation", 3.0}, {"path_length_ratio", nullptr},
      {"by_place", {{"middle", {{"goal", 3}, {"timeout", 1}, {"success_rate", 0.75}}}}}};
  const std::string text = Printed([&](std::FILE* out) { PrintEvalTable(j, out); });
  EXPECT_EQ(text.substr(0, text.find('\n')), "best.wnet on 4 held-out episodes (mlp)");
  EXPECT_NE(text.find("  middle            3         0         0       0        1    0.750\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  all               3         0         0       0        1    0.750\n"), std::string::npos) << text;
  EXPECT_NE(text.find("no episode reached the goal"), std::string::npos);
}

TEST(EvalTables, TheTierTableShowsTheIntervalAndTheOracleWhenFlown) {
  const nlohmann::json t = {{"tier", "T1"}, {"description", "held-out starts"}, {"episodes", 10},
                            {"success_rate", 0.5}, {"ci95", {0.2, 0.8}},
                            {"baselines", {{"straight", 0.1}, {"avoider", 0.3}, {"oracle", 0.9}}},
                            {"parts", nlohmann::json::array()}};
  const std::string text = Printed([&](std::FILE* out) { PrintTierTable(t, out); });
  EXPECT_NE(text.find("T1  held-out starts\n"), std::string::npos) << text;
  EXPECT_NE(text.find("   oracle\n"), std::string::npos) << text;
  EXPECT_NE(text.find("[0.200, 0.800]"), std::string::npos) << text;
  EXPECT_NE(text.find("    0.900\n"), std::string::npos) << text;
}

}  // namespace
}  // namespace wingman::report
