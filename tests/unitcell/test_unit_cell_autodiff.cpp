// The unit cell templated on ceres::Jet: derivatives of a whole curve with respect to the six
// Harthong coefficients agree with central finite differences.
#include <catch2/catch.hpp>
#include <ceres/jet.h>

#include "unitcell/unit_cell.hpp"

using namespace densa;
using namespace densa::unitcell;
using Jet = ceres::Jet<double, 6>;

namespace {
const Material lead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "test"};

template <class T>
std::vector<T> curve(PathKind path, const laws::HarthongCoeffs<T>& c) {
  UnitCellOptions opt;
  opt.rel_tol = 1e-12;
  const auto p = monotone_path(path, lattice_info(Lattice::sc).touching_density(), 0.95, 40);
  LawOptions law;
  const auto out = compact<T>(opt, p, make_law_model<T>(law, lead, c));
  std::vector<T> s;
  for (const auto& pt : out.points) s.push_back(pt.stress[2]);
  return s;
}

std::array<double, 6> as_array(const laws::HarthongCoeffs<double>& c) {
  return {c.a1, c.a2, c.a3, c.b1, c.b2, c.rho0};
}
template <class T>
laws::HarthongCoeffs<T> from_array(const std::array<T, 6>& a) {
  return {a[0], a[1], a[2], a[3], a[4], a[5]};
}
}  // namespace

TEST_CASE("Unit-cell stresses have exact derivatives w.r.t. the Harthong coefficients",
          "[unitcell][autodiff]") {
  // rho0 = 0.6 so that the derivative with respect to rho0 is exercised inside the curve.
  auto base = laws::HarthongCoeffs<double>::from_m(lead.m);
  base.rho0 = 0.6;
  const auto x = as_array(base);
  for (PathKind path : {PathKind::isostatic, PathKind::die}) {
    std::array<Jet, 6> xj;
    for (int i = 0; i < 6; ++i) xj[i] = Jet(x[i], i);
    const auto sj = curve<Jet>(path, from_array(xj));
    for (int i = 0; i < 6; ++i) {
      auto xp = x, xm = x;
      const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
      xp[i] += h;
      xm[i] -= h;
      const auto sp = curve<double>(path, from_array(xp));
      const auto sm = curve<double>(path, from_array(xm));
      for (std::size_t k = 5; k < sj.size(); k += 5) {
        const double fd = (sp[k] - sm[k]) / (2 * h);
        INFO("coefficient " << i << " point " << k);
        CHECK(sj[k].v[i] == Approx(fd).epsilon(1e-5).margin(1e-3 * std::abs(sj[k].a) * 1e-6));
        CHECK(sj[k].a == Approx(curve<double>(path, base)[k]).epsilon(1e-14));
      }
    }
  }
}
