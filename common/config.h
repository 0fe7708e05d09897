// Wingman configuration: Options structs describe themselves; YAML files and `--set key=value`
// override the built-in defaults; unknown keys and bad values are rejected with the key, the value
// and the allowed range.
//
// An Options struct lists its fields once, with their documentation and bounds:
//
//   struct EnvOptions {
//     double speed = 1.0;
//     std::string collision = "dynamic";
//     template <class V> void Visit(V& v) {
//       v.Field("speed", speed, "slave speed v in cells per step (eq. 6.3)", 0.05, 5.0);
//       v.Choice("collision", collision, "master collision rule", {"path", "dynamic"});
//     }
//   };
//
// and nested structs are visited with v.Section("env", env). The same Visit drives the defaults,
// the reader (with validation), and the commented YAML printer (`--print-config`).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace wingman {

// A configuration error: what, where (file or --set), which value, and what is allowed.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace config_detail {

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

template <class T>
std::string TypeName() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) return "unsigned integer";
  else if constexpr (std::is_integral_v<T>) return "integer";
  else if constexpr (std::is_floating_point_v<T>) return "number";
  else if constexpr (std::is_same_v<T, std::string>) return "string";
  else if constexpr (IsVector<T>::value) return "list of " + TypeName<typename T::value_type>();
  else return "value";
}

template <class T>
std::string ToString(const T& value) {
  std::ostringstream os;
  if constexpr (std::is_same_v<T, bool>) {
    os << (value ? "true" : "false");
  } else if constexpr (IsVector<T>::value) {
    os << "[";
    for (size_t i = 0; i < value.size(); ++i) os << (i ? ", " : "") << ToString(value[i]);
    os << "]";
  } else if constexpr (std::is_floating_point_v<T>) {
    os.precision(std::numeric_limits<T>::max_digits10);
    os << value;
  } else {
    os << value;
  }
  return os.str();
}

std::string RangeText(double lo, double hi);
std::string Join(const std::vector<std::string>& items, const std::string& sep);

// Decodes one scalar; throws ConfigError with the key and value on a type mismatch.
template <class T>
T DecodeScalar(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) {
    throw ConfigError("config key '" + key + "': expected a " + TypeName<T>() + ", got a " +
                      (node.IsSequence() ? "list" : node.IsMap() ? "map" : "null"));
  }
  const std::string text = node.Scalar();
  try {
    if constexpr (std::is_same_v<T, bool>) {
      return node.as<bool>();
    } else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) {
      if (!text.empty() && text[0] == '-') throw YAML::BadConversion(node.Mark());
      return node.as<T>();
    } else {
      return node.as<T>();
    }
  } catch (const YAML::Exception&) {
    throw ConfigError("config key '" + key + "': value '" + text + "' is not of type " + TypeName<T>());
  }
}

template <class T>
T Decode(const YAML::Node& node, const std::string& key) {
  if constexpr (IsVector<T>::value) {
    if (!node.IsSequence()) {
      throw ConfigError("config key '" + key + "': expected a " + TypeName<T>() + ", got '" +
                        (node.IsScalar() ? node.Scalar() : std::string("a map")) + "'");
    }
    T out;
    for (size_t i = 0; i < node.size(); ++i) {
      out.push_back(DecodeScalar<typename T::value_type>(node[i], key + "[" + std::to_string(i) + "]"));
    }
    return out;
  } else {
    return DecodeScalar<T>(node, key);
  }
}

template <class T>
YAML::Node Encode(const T& value) {
  YAML::Node node;
  if constexpr (IsVector<T>::value) {
    node = YAML::Node(YAML::NodeType::Sequence);
    for (const auto& item : value) node.push_back(Encode(item));
  } else if constexpr (std::is_floating_point_v<T>) {
    node = ToString(value);  // full precision, round-trips exactly
  } else {
    node = value;
  }
  return node;
}

}  // namespace config_detail

// Builds the YAML tree of an Options struct (its current values).
class ConfigEncoder {
 public:
  explicit ConfigEncoder(YAML::Node node) : node_(std::move(node)) {}

  template <class T>
  void Field(const char* name, T& value, const char*, double = -config_detail::kInf,
             double = config_detail::kInf) {
    node_[name] = config_detail::Encode(value);
  }
  void Choice(const char* name, std::string& value, const char*, const std::vector<std::string>&) {
    node_[name] = value;
  }
  template <class S>
  void Section(const char* name, S& section) {
    YAML::Node child(YAML::NodeType::Map);
    ConfigEncoder sub(child);
    section.Visit(sub);
    node_[name] = child;
  }

 private:
  YAML::Node node_;
};

// Reads a (complete, already merged) YAML tree into an Options struct, validating every value.
class ConfigDecoder {
 public:
  ConfigDecoder(YAML::Node node, std::string prefix) : node_(std::move(node)), prefix_(std::move(prefix)) {}

  template <class T>
  void Field(const char* name, T& value, const char*, double lo = -config_detail::kInf,
             double hi = config_detail::kInf) {
    const std::string key = prefix_ + name;
    const YAML::Node child = static_cast<const YAML::Node&>(node_)[name];
    if (!child) return;
    T decoded = config_detail::Decode<T>(child, key);
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      CheckRange(key, static_cast<double>(decoded), config_detail::ToString(decoded), lo, hi);
    } else if constexpr (config_detail::IsVector<T>::value) {
      if constexpr (std::is_arithmetic_v<typename T::value_type>) {
        for (const auto& item : decoded) {
          CheckRange(key, static_cast<double>(item), config_detail::ToString(item), lo, hi);
        }
      }
    }
    value = std::move(decoded);
  }
  void Choice(const char* name, std::string& value, const char*,
              const std::vector<std::string>& choices);
  template <class S>
  void Section(const char* name, S& section) {
    const YAML::Node child = static_cast<const YAML::Node&>(node_)[name];
    if (!child) return;
    ConfigDecoder sub(child, prefix_ + name + ".");
    section.Visit(sub);
  }

 private:
  static void CheckRange(const std::string& key, double v, const std::string& text, double lo,
                         double hi);
  YAML::Node node_;
  std::string prefix_;
};

// Writes the resolved config as YAML with each key's documentation and allowed values as comments.
class ConfigPrinter {
 public:
  explicit ConfigPrinter(YAML::Emitter& out) : out_(out) {}

  template <class T>
  void Field(const char* name, T& value, const char* doc, double lo = -config_detail::kInf,
             double hi = config_detail::kInf) {
    std::string note = doc;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (lo != -config_detail::kInf || hi != config_detail::kInf) {
        note.append(" ").append(config_detail::RangeText(lo, hi));
      }
    }
    out_ << YAML::Key << name << YAML::Value;
    if constexpr (config_detail::IsVector<T>::value) {
      out_ << YAML::Flow << YAML::BeginSeq;
      for (const auto& item : value) out_ << config_detail::ToString(item);
      out_ << YAML::EndSeq;
    } else {
      out_ << config_detail::ToString(value);
    }
    out_ << YAML::Comment(note);
  }
  void Choice(const char* name, std::string& value, const char* doc,
              const std::vector<std::string>& choices) {
    out_ << YAML::Key << name << YAML::Value << value
         << YAML::Comment(std::string(doc) + " {" + config_detail::Join(choices, ", ") + "}");
  }
  template <class S>
  void Section(const char* name, S& section) {
    out_ << YAML::Key << name << YAML::Value << YAML::BeginMap;
    section.Visit(*this);
    out_ << YAML::EndMap;
  }

 private:
  YAML::Emitter& out_;
};

// Merges `overlay` into `base`, rejecting keys that `base` (the defaults) does not have.
// `source` names where the overlay came from (a file path, "--set"), for the error message.
void MergeChecked(YAML::Node base, const YAML::Node& overlay, const std::string& prefix,
                  const std::string& source);

// Applies one `key.path=value` override (the value parsed as YAML, so lists work: `a=[1,2]`).
void ApplySet(YAML::Node base, const std::string& assignment);

// Loads a YAML file; syntax errors name the file, line and column.
YAML::Node LoadYamlFile(const std::string& path);

template <class Options>
YAML::Node EncodeConfig(Options& options) {
  YAML::Node root(YAML::NodeType::Map);
  ConfigEncoder encoder(root);
  options.Visit(encoder);
  return root;
}

template <class Options>
std::string PrintConfig(Options& options) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  ConfigPrinter printer(out);
  options.Visit(printer);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

// Resolves defaults <- config file (optional) <- --set overrides, and validates the result.
// Throws ConfigError naming the key, the value and what is allowed.
template <class Options>
Options ResolveConfig(const std::string& file, const std::vector<std::string>& sets,
                      Options defaults = Options{}) {
  try {
    YAML::Node tree = EncodeConfig(defaults);
    if (!file.empty()) MergeChecked(tree, LoadYamlFile(file), "", "config file '" + file + "'");
    for (const auto& s : sets) ApplySet(tree, s);
    Options out = defaults;
    ConfigDecoder decoder(tree, "");
    out.Visit(decoder);
    return out;
  } catch (const YAML::Exception& e) {
    // Anything yaml-cpp rejects that the checks above did not name is still bad input.
    throw ConfigError((file.empty() ? std::string("--set") : "config file '" + file + "'") +
                      ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

}  // namespace wingman
