#pragma once
// Synthetic reference curves for the fit tests: the unit cell run with known coefficients
// (generate, perturb, recover), optionally with seeded multiplicative noise.
#include <random>

#include "fit/fit.hpp"
#include "unitcell/unit_cell.hpp"

namespace densa::fit::testing {

inline ReferenceCurve synthetic_curve(double m, PathKind path,
                                      const laws::HarthongCoeffs<double>& truth, double rho_max,
                                      int points, double noise = 0.0, unsigned seed = 0,
                                      unitcell::Lattice lattice = unitcell::Lattice::sc) {
  ReferenceCurve c;
  c.file = "synthetic";
  c.source = "unit cell with known coefficients";
  c.material = Material{"m=" + std::to_string(m), 20.5e6, m, 16e9, 0.44, 1.0, "test"};
  c.lattice = lattice;
  c.path = path;
  const double rho_start = unitcell::lattice_info(c.lattice).touching_density();
  const auto p = unitcell::monotone_path(path, rho_start, rho_max, points);
  const double e_star = laws::effective_modulus(16e9, 0.44, 16e9, 0.44);
  const laws::HarthongParams<double> hp{truth, 20.5e6, e_star};
  unitcell::UnitCellOptions cell;
  cell.lattice = lattice;
  const auto out = unitcell::compact<double>(cell, p, LawModel<double>(hp));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> eps(0.0, noise);
  for (std::size_t i = 1; i < out.points.size(); ++i) {
    c.rho.push_back(out.points[i].rho);
    c.szz.push_back(out.points[i].stress[2] * (noise > 0 ? std::exp(eps(rng)) : 1.0));
    c.sxx.push_back(out.points[i].stress[0]);
    c.syy.push_back(out.points[i].stress[1]);
  }
  return c;
}

}  // namespace densa::fit::testing
