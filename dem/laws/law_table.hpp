#pragma once
// The one registration table of normal contact laws. Adding a law: one header in dem/laws/,
// one row here, one test file in tests/laws/.
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace densa::laws {

enum class LawKind { hertz, storakers, harthong };

struct LawInfo {
  LawKind kind;
  std::string_view name;     // the CLI and file spelling
  std::string_view summary;  // one line for --help
  bool reads_local_density;  // needs the Voronoi local solid fraction
  bool has_history;          // keeps per-contact state (plastic overlap, current force)
};

inline constexpr std::array<LawInfo, 3> kLawTable{{
    {LawKind::hertz, "hertz", "Hertz elastic contact", false, false},
    {LawKind::storakers, "storakers",
     "Storakers rigid-plastic power-law hardening, elastic unloading", false, true},
    {LawKind::harthong, "harthong",
     "Harthong et al. 2009 high-density incremental law (Voronoi local solid fraction)", true,
     true},
}};

inline const LawInfo& law_info(LawKind k) {
  for (const auto& row : kLawTable)
    if (row.kind == k) return row;
  return kLawTable[0];  // unreachable: every enumerator has a row
}

inline std::optional<LawKind> law_from_name(std::string_view name) {
  for (const auto& row : kLawTable)
    if (row.name == name) return row.kind;
  return std::nullopt;
}

// "hertz, storakers, harthong": for error messages naming the allowed values.
inline std::string law_names() {
  std::string s;
  for (const auto& row : kLawTable) {
    if (!s.empty()) s += ", ";
    s += row.name;
  }
  return s;
}

}  // namespace densa::laws
