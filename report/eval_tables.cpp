#include "report/eval_tables.h"

#include <fmt/format.h>

#include <string>

namespace wingman::report {

void PrintEvalTable(const nlohmann::json& j, std::FILE* out) {
  const auto num = [&](const char* k) { return j[k].is_number() ? j[k].get<double>() : -1.0; };
  std::fprintf(out, "%s on %ld %s episodes (%s)\n", j["checkpoint"].get<std::string>().c_str(),
               static_cast<long>(j["episodes"].get<int64_t>()), j["set"].get<std::string>().c_str(),
               j["architecture"].get<std::string>().c_str());
  std::fprintf(out, "  %-12s %6s %9s %9s %7s %8s %8s\n", "place", "goal", "building", "master", "out",
               "timeout", "success");
  const auto row = [out](const std::string& name, const nlohmann::json& c) {
    std::fprintf(out, "  %-12s %6ld %9ld %9ld %7ld %8ld %8.3f\n", name.c_str(),
                 static_cast<long>(c.value("goal", 0L)), static_cast<long>(c.value("collision_building", 0L)),
                 static_cast<long>(c.value("collision_master", 0L)), static_cast<long>(c.value("out_of_map", 0L)),
                 static_cast<long>(c.value("timeout", 0L)), c.value("success_rate", 0.0));
  };
  for (const char* place : {"near-start", "middle", "near-goal"}) {
    if (j.contains("by_place") && j["by_place"].contains(place)) row(place, j["by_place"][place]);
  }
  row("all", j);
  std::fprintf(out, "  mean return %.2f; min separation from the master %.2f cells (mean per episode %.2f)\n",
               num("mean_return"), num("min_separation"), num("mean_min_separation"));
  if (j["path_length_ratio"].is_number()) {
    std::fprintf(out, "  goal episodes: flown %.1f cells against %.1f of the smoothed FM² path (ratio %.3f)\n",
                 num("path_length"), num("fm2_path_length"), num("path_length_ratio"));
  } else {
    std::fprintf(out, "  no episode reached the goal: no path length\n");
  }
}

void PrintTierTable(const nlohmann::json& t, std::FILE* out) {
  const auto ci = [](const nlohmann::json& j) {
    return j.contains("ci95") ? fmt::format("[{:.3f}, {:.3f}]", j["ci95"][0].get<double>(), j["ci95"][1].get<double>())
                              : std::string("-");
  };
  std::fprintf(out, "%s  %s\n", t["tier"].get<std::string>().c_str(), t["description"].get<std::string>().c_str());
  const bool oracle = t["baselines"].contains("oracle");
  std::fprintf(out, "  %-12s %8s %8s %18s %9s %8s%s\n", "part", "episodes", "success", "95% interval", "straight",
               "avoider", oracle ? "   oracle" : "");
  const auto row = [&](const std::string& name, const nlohmann::json& j) {
    std::fprintf(out, "  %-12s %8ld %8.3f %18s %9.3f %8.3f", name.c_str(),
                 static_cast<long>(j["episodes"].get<int64_t>()), j.value("success_rate", 0.0), ci(j).c_str(),
                 j["baselines"].value("straight", 0.0), j["baselines"].value("avoider", 0.0));
    if (oracle) std::fprintf(out, " %8.3f", j["baselines"].value("oracle", 0.0));
    std::fprintf(out, "\n");
  };
  if (t["parts"].size() > 1) {
    for (const auto& p : t["parts"]) row(p["part"].get<std::string>(), p);
  }
  row("all", t);
  for (const char* place : {"near-start", "middle", "near-goal"}) {
    if (t.contains("by_place") && t["by_place"].contains(place)) {
      std::fprintf(out, "    %-10s %8ld %8.3f %18s\n", place,
                   static_cast<long>(t["by_place"][place]["episodes"].get<int64_t>()),
                   t["by_place"][place].value("success_rate", 0.0), ci(t["by_place"][place]).c_str());
    }
  }
}

}  // namespace wingman::report
