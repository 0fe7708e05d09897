// The records of metrics.jsonl as the run's scalars: what a record is, its step, its numbers.
//
// A record is one JSON object (common/run_record.h). Its kind is the string under "type", else
// "record" (an evaluation record's "kind" is the evaluation's kind). Its step is "env_steps". Its scalars
// are its numeric fields, nested objects flattened with '/' ("train": {"loss": x} is
// "train/loss"); strings, booleans, nulls and arrays are not scalars. Non-finite numbers are not
// scalars either: metrics.jsonl stores them as null.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace wingman {

// "type", else "record".
std::string RecordKind(const nlohmann::json& record);

// The record's "env_steps" when it is a number.
std::optional<int64_t> RecordEnvSteps(const nlohmann::json& record);

// One scalar of a record: its flattened name ("train/loss") and the JSON number itself, which
// keeps integers exact.
struct RecordScalar {
  std::string name;
  nlohmann::json value;
};

// The numeric fields of `record`, depth first in key order.
std::vector<RecordScalar> RecordScalars(const nlohmann::json& record);

}  // namespace wingman
