// A strict reader of the Prometheus text exposition format (0.0.4) for the tests: it rejects what
// Prometheus would reject (bad names, bad label syntax, a family split in two, a sample without
// its TYPE, duplicate series) so that "parse it back" really checks the format.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace wingman::dashboard::testing {

struct PromSample {
  std::string name;
  std::map<std::string, std::string> labels;
  double value = 0;
};

struct PromFamily {
  std::string type, help;
  std::vector<PromSample> samples;
};

// Throws std::runtime_error with the line number on any violation.
std::map<std::string, PromFamily> ParsePrometheusText(const std::string& text);

// The value of the sample with exactly these labels; throws if absent.
double PromValue(const std::map<std::string, PromFamily>& families, const std::string& name,
                 const std::map<std::string, std::string>& labels);

}  // namespace wingman::dashboard::testing
