#pragma once
// The one name <-> enum parser: every option that names a value (law, path, lattice, h
// convention, the fit's choices) is a table of {name, value} rows read by these functions, so
// the allowed values in an error message are the table itself.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "dem/common/error.hpp"

namespace densa::inline common {

template <class E>
struct Named {
  std::string_view name;
  E value;
};

template <class E, std::size_t N>
std::optional<E> from_name(const std::array<Named<E>, N>& table, std::string_view name) {
  for (const auto& row : table)
    if (row.name == name) return row.value;
  return std::nullopt;
}

template <class E, std::size_t N>
std::string_view name_of(const std::array<Named<E>, N>& table, E value) {
  for (const auto& row : table)
    if (row.value == value) return row.name;
  return "?";
}

// "a, b, c"
template <class E, std::size_t N>
std::string names_of(const std::array<Named<E>, N>& table) {
  std::string s;
  for (const auto& row : table) {
    if (!s.empty()) s += ", ";
    s += row.name;
  }
  return s;
}

// The value named `name`, or an InputError naming `what` (an option or a file field) and the
// allowed values.
template <class E, std::size_t N>
E parse_name(const std::array<Named<E>, N>& table, std::string_view name, std::string_view what) {
  if (const auto v = from_name(table, name)) return *v;
  throw InputError(std::string(what) + ": unknown value '" + std::string(name) + "' (allowed: " +
                   names_of(table) + ")");
}

}  // namespace densa::inline common
