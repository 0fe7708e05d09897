#include "prometheus_parse.h"

#include <cstdlib>
#include <limits>
#include <set>
#include <stdexcept>

namespace wingman::dashboard::testing {
namespace {

bool NameChar(char c, bool first) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':' ||
         (!first && c >= '0' && c <= '9');
}

[[noreturn]] void Fail(int line, const std::string& why) {
  throw std::runtime_error("line " + std::to_string(line) + ": " + why);
}

std::string ReadName(const std::string& s, size_t* i, int line, bool label) {
  const size_t start = *i;
  while (*i < s.size() && NameChar(s[*i], *i == start) && !(label && s[*i] == ':')) ++*i;
  if (*i == start) Fail(line, "expected a name at column " + std::to_string(start));
  return s.substr(start, *i - start);
}

double ReadValue(const std::string& text, int line) {
  if (text == "NaN") return std::numeric_limits<double>::quiet_NaN();
  if (text == "+Inf") return std::numeric_limits<double>::infinity();
  if (text == "-Inf") return -std::numeric_limits<double>::infinity();
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') Fail(line, "bad value '" + text + "'");
  return v;
}

}  // namespace

std::map<std::string, PromFamily> ParsePrometheusText(const std::string& text) {
  std::map<std::string, PromFamily> out;
  std::set<std::string> closed;  // families already finished (may not reappear)
  std::set<std::string> series;
  std::string current;
  int n = 0;
  size_t pos = 0;
  if (!text.empty() && text.back() != '\n') throw std::runtime_error("text must end with a newline");
  while (pos < text.size()) {
    const size_t eol = text.find('\n', pos);
    const std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++n;
    if (line.empty()) continue;
    auto open = [&](const std::string& name) {
      if (name != current) {
        if (closed.count(name)) Fail(n, "family '" + name + "' split in two");
        if (!current.empty()) closed.insert(current);
        current = name;
      }
    };
    if (line[0] == '#') {
      size_t i = 1;
      while (i < line.size() && line[i] == ' ') ++i;
      const size_t sp = line.find(' ', i);
      const std::string word = line.substr(i, sp - i);
      if (word != "HELP" && word != "TYPE") continue;  // a plain comment
      if (sp == std::string::npos) Fail(n, word + " without a metric name");
      size_t j = sp + 1;
      const std::string name = ReadName(line, &j, n, false);
      open(name);
      const std::string rest = j < line.size() ? line.substr(j + 1) : "";
      if (word == "TYPE") {
        static const std::set<std::string> kTypes = {"counter", "gauge", "histogram", "summary",
                                                     "untyped"};
        if (!kTypes.count(rest)) Fail(n, "bad type '" + rest + "'");
        if (!out[name].type.empty()) Fail(n, "second TYPE for '" + name + "'");
        if (!out[name].samples.empty()) Fail(n, "TYPE after samples of '" + name + "'");
        out[name].type = rest;
      } else {
        out[name].help = rest;
      }
      continue;
    }
    size_t i = 0;
    PromSample s;
    s.name = ReadName(line, &i, n, false);
    open(s.name);
    if (out[s.name].type.empty()) Fail(n, "sample of '" + s.name + "' before its TYPE");
    std::string key = s.name + "{";
    if (i < line.size() && line[i] == '{') {
      ++i;
      while (i < line.size() && line[i] != '}') {
        const std::string label = ReadName(line, &i, n, true);
        if (i + 1 >= line.size() || line[i] != '=' || line[i + 1] != '"') {
          Fail(n, "expected =\" after label '" + label + "'");
        }
        i += 2;
        std::string value;
        while (i < line.size() && line[i] != '"') {
          if (line[i] == '\\') {
            if (i + 1 >= line.size()) Fail(n, "dangling backslash");
            const char e = line[i + 1];
            if (e == 'n') value.push_back('\n');
            else if (e == '\\' || e == '"') value.push_back(e);
            else Fail(n, std::string("bad escape \\") + e);
            i += 2;
          } else {
            value.push_back(line[i++]);
          }
        }
        if (i >= line.size()) Fail(n, "unterminated label value");
        ++i;  // closing quote
        if (!s.labels.emplace(label, value).second) Fail(n, "duplicate label '" + label + "'");
        if (i < line.size() && line[i] == ',') ++i;
      }
      if (i >= line.size()) Fail(n, "unterminated label set");
      ++i;  // '}'
    }
    for (const auto& [k, v] : s.labels) key += k + "=" + v + ",";
    if (!series.insert(key).second) Fail(n, "duplicate series " + key + "}");
    if (i >= line.size() || line[i] != ' ') Fail(n, "expected a space before the value");
    const std::string rest = line.substr(i + 1);
    const size_t sp = rest.find(' ');  // an optional timestamp follows
    s.value = ReadValue(rest.substr(0, sp), n);
    out[s.name].samples.push_back(std::move(s));
  }
  return out;
}

double PromValue(const std::map<std::string, PromFamily>& families, const std::string& name,
                 const std::map<std::string, std::string>& labels) {
  const auto it = families.find(name);
  if (it == families.end()) throw std::runtime_error("no family " + name);
  for (const auto& s : it->second.samples) {
    if (s.labels == labels) return s.value;
  }
  throw std::runtime_error("no sample of " + name + " with these labels");
}

}  // namespace wingman::dashboard::testing
