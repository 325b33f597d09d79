#pragma once
// YAML allows no key twice in one mapping, but yaml-cpp reads such a file and answers a lookup
// with one of the values: a map yaml with two `resolution:` lines, or a parameter file whose
// section is pasted twice, would silently use one of them. Every drl YAML reader calls this
// first, so a repeated key is an error naming the file, the key and both lines.

#include <yaml-cpp/yaml.h>

#include <map>
#include <string>

#include "drl/core/error.hpp"

namespace drl::detail {

/// Throws drl::Error when a mapping anywhere in `node` holds a key twice.
inline void requireUniqueKeys(const YAML::Node& node, const std::string& file) {
  if (node.IsSequence()) {
    for (const auto& item : node) requireUniqueKeys(item, file);
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> first_line;
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("<non-scalar>");
    const int line = kv.first.Mark().line + 1;
    if (const auto [it, inserted] = first_line.emplace(key, line); !inserted) {
      throw Error("'" + file + "' line " + std::to_string(line) + ": key '" + key +
                  "' appears twice (first on line " + std::to_string(it->second) + ")");
    }
    requireUniqueKeys(kv.second, file);
  }
}

}  // namespace drl::detail
