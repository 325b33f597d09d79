#pragma once
// Enum <-> name conversions driven by one table per enum: each value's name is written once,
// and printing and parsing read the same table, so they cannot drift apart.

#include <cstddef>
#include <optional>
#include <string_view>

namespace drl {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// The name `value` has in `names`, or `unknown` when the table does not list it (a value cast
/// from an out-of-range integer).
template <class E, std::size_t N>
constexpr const char* enumName(E value, const EnumName<E> (&names)[N], const char* unknown) {
  for (const EnumName<E>& entry : names)
    if (entry.value == value) return entry.name;
  return unknown;
}

/// The value named `name` in `names`, or nothing when no entry has that name.
template <class E, std::size_t N>
constexpr std::optional<E> enumFromName(std::string_view name, const EnumName<E> (&names)[N]) {
  for (const EnumName<E>& entry : names)
    if (name == entry.name) return entry.value;
  return std::nullopt;
}

}  // namespace drl
