#pragma once
// Reference curves for the fit: a curve file with the material, lattice, path and source in its
// metadata, validated (sorted rho, finite non-negative stresses, known path and lattice).
//
// Required metadata: material, sigma0_MPa, m, E_GPa, nu, lattice, path, source.
// Required columns: rho, szz_MPa (axial; for isostatic curves any axis). Optional: sxx_MPa,
// syy_MPa, p_MPa. Units: stresses in MPa in the file, Pa in memory.
#include <cmath>
#include <string>
#include <vector>

#include "dem/io/curve_file.hpp"
#include "dem/common/material.hpp"
#include "unitcell/lattice.hpp"
#include "unitcell/strain_path.hpp"

namespace densa::fit {

struct ReferenceCurve {
  std::string file;  // where it came from (for messages and the report)
  std::string source;
  Material material;
  unitcell::Lattice lattice = unitcell::Lattice::sc;
  PathKind path = PathKind::isostatic;
  std::vector<double> rho;
  std::vector<double> szz, sxx, syy;  // [Pa]; sxx/syy empty when the file has none
  double weight = 1.0;                // user weight of the whole curve

  std::string label() const;  // "lead sc isostatic (file)"
  // The lateral stress of point i, (sxx + syy)/2 (sxx alone without syy); NaN without sxx.
  double lateral(std::size_t i) const {
    if (sxx.empty()) return std::nan("");
    return syy.empty() ? sxx[i] : 0.5 * (sxx[i] + syy[i]);
  }
};

// Validates a parsed curve file as a reference curve; errors name `name` and the field.
ReferenceCurve reference_from_curve_file(const io::CurveFile& f, const std::string& name);
ReferenceCurve read_reference_curve(const std::string& path);

}  // namespace densa::fit
