#pragma once
// Harthong coefficient files (JSON), written by `densa fit` and read by `--coeffs`:
//   { "law": "harthong", "h_convention": "delta/2", "particles": "volume-conserving" | "rigid",
//     "coefficients": { "a1": .., "a2": .., "a3": .., "b1": .., "b2": .., "rho0": .. },
//   or, from an m-family fit, "m_formula": { "k0": .. "k9": .., "rho0": .. } (the coefficients
//   then follow each material's m),
//     ... provenance (tool, version, data, material, errors) ... }
#include <map>
#include <optional>
#include <string>

#include "dem/laws/harthong.hpp"

namespace densa::io {

struct CoeffsFile {
  laws::HarthongCoeffs<double> coeffs{};
  // Set by an m-family fit: the coefficients then follow each material's m (rho0 in coeffs).
  std::optional<laws::MFormula<double>> m_formula;
  laws::HConvention h_convention = laws::HConvention::half_overlap;
  // Fitted with volume-conserving particles: the coefficients hold only with them.
  bool volume_conserving = false;
  std::optional<double> surface_fraction;  // fitted with them, in [0, 1]
  std::map<std::string, std::string> provenance;  // other top-level string fields
};

// Throws InputError naming the file and the field (missing, not a number, out of range).
CoeffsFile read_coeffs_file(const std::string& path);
CoeffsFile parse_coeffs_text(const std::string& text, const std::string& name);

laws::HConvention parse_h_convention(const std::string& s, const std::string& where);

}  // namespace densa::io
