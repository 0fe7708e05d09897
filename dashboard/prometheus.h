// The Prometheus text exposition format (version 0.0.4): "# HELP", "# TYPE" and one sample per
// line, `name{label="value",...} value`, with each metric family written once, as a whole.
// RenderRuns writes the dashboard's figures as wingman_* families labelled by run and worker.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "dashboard/run_model.h"

namespace wingman::dashboard {

using Labels = std::vector<std::pair<std::string, std::string>>;

class PrometheusWriter {
 public:
  // Starts a family; type is counter | gauge. Throws std::invalid_argument for a bad name/type.
  void Family(const std::string& name, const std::string& type, const std::string& help);
  // A sample of the current family.
  void Sample(const Labels& labels, double value);
  const std::string& text() const { return text_; }

 private:
  std::string text_;
  std::string family_;
};

// Metric names: [a-zA-Z_:][a-zA-Z0-9_:]*; anything else becomes '_'.
std::string SanitizeMetricName(const std::string& name);
bool IsValidMetricName(const std::string& name);
std::string EscapeLabelValue(const std::string& value);  // \\, \" and \n
std::string FormatValue(double value);                    // NaN, +Inf, -Inf, shortest round-trip

// Every wingman_* family for these runs (alive/lost evaluated at `now`, the dashboard clock).
std::string RenderRuns(const std::map<std::string, RunModel>& runs, double now);

}  // namespace wingman::dashboard
