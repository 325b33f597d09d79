#pragma once
// A reader for flat "key: value" YAML files such as ROS map_server map descriptions. It covers
// scalars, quoted strings and flow sequences ([a, b, c]) with '#' comments: exactly what those
// files use, so the map loader needs no YAML library. Nested documents (parameter files) go
// through yaml-cpp in the examples instead.

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "drl/core/error.hpp"

namespace drl {

class FlatYaml {
 public:
  static FlatYaml load(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error("cannot open '" + path + "'");
    FlatYaml doc;
    doc.path_ = path;
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      line = stripComment(line);
      if (trim(line).empty() || trim(line) == "---") continue;
      const auto colon = line.find(':');
      if (colon == std::string::npos) {
        throw Error("'" + path + "' line " + std::to_string(line_no) + ": expected 'key: value'");
      }
      const std::string key = trim(line.substr(0, colon));
      const std::string value = unquote(trim(line.substr(colon + 1)));
      if (key.empty()) throw Error("'" + path + "' line " + std::to_string(line_no) + ": empty key");
      doc.values_[key] = value;
    }
    return doc;
  }

  bool has(const std::string& key) const { return values_.count(key) != 0; }
  const std::map<std::string, std::string>& values() const { return values_; }

  std::string string(const std::string& key) const { return raw(key); }

  double number(const std::string& key) const { return parseNumber(raw(key), key); }
  double number(const std::string& key, double fallback) const {
    return has(key) ? number(key) : fallback;
  }

  std::vector<double> numbers(const std::string& key) const {
    std::string v = raw(key);
    if (v.size() < 2 || v.front() != '[' || v.back() != ']') {
      throw Error("'" + path_ + "': '" + key + "' must be a list like [x, y, yaw], got '" + v + "'");
    }
    v = v.substr(1, v.size() - 2);
    std::vector<double> out;
    std::stringstream ss(v);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(parseNumber(trim(item), key));
    return out;
  }

 private:
  const std::string& raw(const std::string& key) const {
    auto it = values_.find(key);
    if (it == values_.end()) throw Error("'" + path_ + "': missing required key '" + key + "'");
    return it->second;
  }

  double parseNumber(const std::string& s, const std::string& key) const {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size()) {
      throw Error("'" + path_ + "': '" + key + "' must be a number, got '" + s + "'");
    }
    return v;
  }

  static std::string trim(const std::string& s) {
    std::size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
    return s.substr(b, e - b);
  }
  static std::string stripComment(const std::string& s) {
    char quote = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const char c = s[i];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '#' && (i == 0 || std::isspace(static_cast<unsigned char>(s[i - 1])))) {
        return s.substr(0, i);
      }
    }
    return s;
  }
  static std::string unquote(const std::string& s) {
    if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
      return s.substr(1, s.size() - 2);
    }
    return s;
  }

  std::string path_;
  std::map<std::string, std::string> values_;
};

}  // namespace drl
