#pragma once
// The YAML section reader behind every parameter-file loader (yaml-cpp). Every key must be
// known: an unknown or misspelt key is an error naming the file, the key path and the valid
// keys, so a typo never silently leaves a default in place. Only keys present override the
// values already in the configuration (its defaults).

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "drl/adapters/yaml_duplicate_keys.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"

namespace drl::detail {

class YamlSection {
 public:
  YamlSection(const YAML::Node& node, std::string path, std::string file)
      : node_(node),
        present_(node.IsDefined() && !node.IsNull()),
        path_(std::move(path)),
        file_(std::move(file)) {
    if (present_ && !node_.IsMap()) fail("must be a mapping of key: value");
  }

  template <class T>
  YamlSection& field(const std::string& key, T& value) {
    known_.push_back(key);
    if (!present_) return *this;
    const YAML::Node v = std::as_const(node_)[key];
    if (!v.IsDefined() || v.IsNull()) return *this;
    try {
      if constexpr (std::is_same_v<T, bool>) {
        value = v.as<bool>();
      } else if constexpr (std::is_floating_point_v<T>) {
        const double d = v.as<double>();
        if (std::isnan(d)) fail(key + ": must be a number, not NaN");  // .inf is allowed (no limit)
        value = static_cast<T>(d);
      } else if constexpr (std::is_integral_v<T>) {
        const long long i = v.as<long long>();
        if (i < 0 && std::is_unsigned_v<T>) fail(key + ": must not be negative");
        // Never wrap: 5000000000 in a 32-bit field is an error, not 705032704.
        if (std::cmp_less(i, std::numeric_limits<T>::min()) ||
            std::cmp_greater(i, std::numeric_limits<T>::max())) {
          fail(key + ": " + std::to_string(i) + " is out of range (at most " +
               std::to_string(std::numeric_limits<T>::max()) + ")");
        }
        value = static_cast<T>(i);
      } else {
        value = v.as<T>();
      }
    } catch (const YAML::Exception&) {
      fail(key + ": cannot read value '" +
           (v.IsScalar() ? v.Scalar() : std::string("<non-scalar>")) + "'");
    }
    return *this;
  }

  /// An angle given in degrees in the file, stored in radians.
  YamlSection& degreesField(const std::string& key, double& radians_value) {
    double d = degrees(radians_value);
    field(key, d);
    radians_value = radians(d);
    return *this;
  }

  template <class E>
  YamlSection& enumField(const std::string& key, E& value, const std::map<std::string, E>& names) {
    std::string s;
    for (const auto& [n, e] : names)
      if (e == value) s = n;
    field(key, s);
    auto it = names.find(s);
    if (it == names.end()) {
      std::string valid;
      for (const auto& [n, e] : names) valid += (valid.empty() ? "" : ", ") + n;
      fail(key + ": unknown value '" + s + "' (valid: " + valid + ")");
    }
    value = it->second;
    return *this;
  }

  YamlSection section(const std::string& key) {
    known_.push_back(key);
    const YAML::Node child =
        present_ ? std::as_const(node_)[key] : YAML::Node(YAML::NodeType::Undefined);
    return YamlSection(child, path_.empty() ? key : path_ + "." + key, file_);
  }

  /// Call after declaring every field: rejects keys that were not declared.
  void checkNoUnknownKeys() const {
    if (!present_) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
        std::string valid;
        for (const auto& k : known_) valid += (valid.empty() ? "" : ", ") + k;
        fail("unknown key '" + key + "' (valid keys here: " + valid + ")");
      }
    }
  }

  /// An error naming the file (and this section's path) when `ok` is false.
  void require(bool ok, const std::string& what) const {
    if (!ok) fail(what);
  }

  /// Runs this section's configuration's validate(), naming the file and the section's path
  /// in the error it throws (a key's own name is in the error already).
  template <class F>
  void validatedHere(F&& validate) const {
    try {
      validate();
    } catch (const Error& err) {
      fail(err.what());
    }
  }

  /// Runs a configuration's own validate(), naming the file in the error it throws.
  template <class F>
  void validated(F&& validate) const {
    try {
      validate();
    } catch (const Error& err) {
      throw Error("parameter file '" + file_ + "': " + err.what());
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error("parameter file '" + file_ + "': " + (path_.empty() ? "" : path_ + ".") + what);
  }
  YAML::Node node_;
  bool present_ = false;
  std::string path_, file_;
  std::vector<std::string> known_;
};

/// The parsed file; a missing or malformed file is a drl::Error naming it.
inline YAML::Node loadYamlFile(const std::string& file) {
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw Error("cannot open parameter file '" + file + "'");
  } catch (const YAML::Exception& e) {
    throw Error("parameter file '" + file + "' is not valid YAML: " + e.what());
  }
}

/// Every loader's frame: read(top, config) declares the top-level sections of `root` (parsed
/// from `origin`, the file name or e.g. "parameter dict" in messages) into a copy of `out`;
/// after the unknown-key check, check(top, config) tests the values read. The copy replaces
/// `out` only when all of that passed (all or nothing). An empty document overrides nothing.
template <class Config, class Read, class Check>
void loadYamlConfigNode(const YAML::Node& root, const std::string& origin, Config& out, Read&& read,
                        Check&& check) {
  if (root.IsNull()) return;
  Config config = out;
  requireUniqueKeys(root, origin);
  YamlSection top(root, "", origin);
  read(top, config);
  top.checkNoUnknownKeys();
  check(std::as_const(top), std::as_const(config));
  out = std::move(config);
}

/// The same from a parameter file; a missing or malformed file is a drl::Error naming it.
template <class Config, class Read, class Check>
void loadYamlConfig(const std::string& file, Config& out, Read&& read, Check&& check) {
  loadYamlConfigNode(loadYamlFile(file), file, out, std::forward<Read>(read),
                     std::forward<Check>(check));
}

}  // namespace drl::detail
