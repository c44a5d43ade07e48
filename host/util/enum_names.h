// Enum values by name, for messages, reports and the command line: one table per enum.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <utility>

namespace radiosity {

template <typename Enum, size_t N>
using EnumNames = std::array<std::pair<Enum, const char*>, N>;

// The name of `value`, "?" for a value the table lacks.
template <typename Enum, size_t N>
const char* name_of(const EnumNames<Enum, N>& names, Enum value) {
  for (const auto& [v, name] : names) {
    if (v == value) return name;
  }
  return "?";
}

// The value named `name` into `value`; false, and `value` left alone, for a name not listed.
template <typename Enum, size_t N>
bool value_named(const EnumNames<Enum, N>& names, const std::string& name, Enum* value) {
  for (const auto& [v, n] : names) {
    if (name == n) {
      *value = v;
      return true;
    }
  }
  return false;
}

}  // namespace radiosity
