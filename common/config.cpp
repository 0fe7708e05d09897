#include "common/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>

namespace wingman {
namespace config_detail {

std::string RangeText(double lo, double hi) {
  auto fmt = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  if (lo == -kInf) return "(<= " + fmt(hi) + ")";
  if (hi == kInf) return "(>= " + fmt(lo) + ")";
  return "[" + fmt(lo) + ", " + fmt(hi) + "]";
}

std::string Join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

}  // namespace config_detail

void ConfigDecoder::Choice(const char* name, std::string& value, const char*,
                           const std::vector<std::string>& choices) {
  const std::string key = prefix_ + name;
  const YAML::Node child = static_cast<const YAML::Node&>(node_)[name];
  if (!child) return;
  const auto decoded = config_detail::Decode<std::string>(child, key);
  if (std::find(choices.begin(), choices.end(), decoded) == choices.end()) {
    throw ConfigError("config key '" + key + "': value '" + decoded + "' is not one of {" +
                      config_detail::Join(choices, ", ") + "}");
  }
  value = decoded;
}

void ConfigDecoder::CheckRange(const std::string& key, double v, const std::string& text, double lo,
                               double hi) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    throw ConfigError("config key '" + key + "': value " + text + " is out of the allowed range " +
                      config_detail::RangeText(lo, hi));
  }
}

namespace {

std::vector<std::string> KeysOf(const YAML::Node& map) {
  std::vector<std::string> keys;
  for (const auto& kv : map) keys.push_back(kv.first.Scalar());
  return keys;
}

}  // namespace

void MergeChecked(YAML::Node base, const YAML::Node& overlay, const std::string& prefix,
                  const std::string& source) {
  if (!overlay || overlay.IsNull()) return;
  if (!overlay.IsMap()) {
    throw ConfigError(source + ": expected a map of keys" +
                      (prefix.empty() ? std::string() : " under '" + prefix + "'") + " (line " +
                      std::to_string(overlay.Mark().line + 1) + ")");
  }
  for (const auto& kv : overlay) {
    if (!kv.first.IsScalar()) {
      throw ConfigError(source + ": a key" +
                        (prefix.empty() ? std::string() : " under '" + prefix + "'") + " (line " +
                        std::to_string(kv.first.Mark().line + 1) + ") is not a plain name");
    }
    const std::string name = kv.first.Scalar();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    const YAML::Node& const_base = base;
    if (!const_base[name]) {
      const bool from_file = kv.first.Mark().line >= 0 && source.rfind("--set", 0) != 0;
      throw ConfigError(source + ": unknown key '" + key + "'" +
                        (from_file ? " (line " + std::to_string(kv.first.Mark().line + 1) + ")"
                                   : std::string()) +
                        "; known keys" +
                        (prefix.empty() ? std::string() : " of '" + prefix + "'") + ": " +
                        config_detail::Join(KeysOf(base), ", "));
    }
    YAML::Node target = base[name];
    if (target.IsMap()) {
      MergeChecked(target, kv.second, key, source);
    } else {
      base[name] = kv.second;
    }
  }
}

void ApplySet(YAML::Node base, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set '" + assignment + "': expected key=value");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + key + ": value '" + text + "' is not valid YAML: " + e.msg);
  }
  if (!value || value.IsNull()) value = YAML::Node(text);
  // Build {a: {b: {c: value}}} and merge it with the same checks as a file.
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  YAML::Node overlay(YAML::NodeType::Map);
  YAML::Node cursor = overlay;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    cursor[parts[i]] = YAML::Node(YAML::NodeType::Map);
    cursor.reset(cursor[parts[i]]);  // rebind (operator= would overwrite the content)
  }
  cursor[parts.back()] = value;
  MergeChecked(base, overlay, "", "--set " + key);
}

YAML::Node LoadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config file '" + path + "': cannot be opened");
  try {
    return YAML::Load(in);
  } catch (const YAML::ParserException& e) {
    throw ConfigError("config file '" + path + "': line " + std::to_string(e.mark.line + 1) +
                      ", column " + std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

}  // namespace wingman
