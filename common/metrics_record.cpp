#include "common/metrics_record.h"

#include <cmath>

namespace wingman {
namespace {

void Flatten(const nlohmann::json& object, const std::string& prefix,
             std::vector<RecordScalar>* out) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    const std::string name = prefix.empty() ? it.key() : prefix + "/" + it.key();
    const nlohmann::json& v = it.value();
    if (v.is_object()) {
      Flatten(v, name, out);
    } else if (v.is_number() && std::isfinite(v.get<double>())) {
      out->push_back({name, v});
    }
  }
}

}  // namespace

std::string RecordKind(const nlohmann::json& record) {
  auto it = record.find("type");
  return it != record.end() && it->is_string() ? it->get<std::string>() : "record";
}

std::optional<int64_t> RecordEnvSteps(const nlohmann::json& record) {
  auto it = record.find("env_steps");
  if (it == record.end() || !it->is_number()) return std::nullopt;
  if (it->is_number_float()) return static_cast<int64_t>(it->get<double>());
  return it->get<int64_t>();
}

std::vector<RecordScalar> RecordScalars(const nlohmann::json& record) {
  std::vector<RecordScalar> out;
  if (record.is_object()) Flatten(record, "", &out);
  return out;
}

}  // namespace wingman
