// DEM engine: single-particle cells against the exact unit cell, a 2x2x2 lattice, the Hertz
// collision, quasi-static wall stress against Love-Weber, bad input.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "dem/engine.hpp"
#include "dem/error.hpp"
#include "unitcell/unit_cell.hpp"

using namespace densa;
using namespace densa::dem;

namespace {
const double R = 0.15e-3;
const Material lead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "test"};

LawOptions law_of(laws::LawKind k) {
  LawOptions o;
  o.kind = k;
  return o;
}

Packing lattice(int cells, bool periodic) {
  Packing p;
  const double a = 2 * R;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k) {
        p.centres.emplace_back(a * (i + 0.5), a * (j + 0.5), a * (k + 0.5));
        p.radii.push_back(R);
      }
  p.lo.setZero();
  p.hi = Eigen::Vector3d::Constant(a * cells);
  p.periodic = {periodic, periodic, periodic};
  return p;
}

// The exact unit cell at the DEM's measured densities: szz [Pa].
std::vector<double> unit_cell_szz(const CompactionResult& r, laws::LawKind k, Loading load) {
  unitcell::StrainPath path{"dem", {}};
  const Eigen::Vector3d d = load == Loading::isostatic ? Eigen::Vector3d(-1, -1, -1)
                                                       : Eigen::Vector3d(0, 0, -1);
  double prev = std::numbers::pi / 6;
  for (std::size_t i = 1; i < r.curve.size(); ++i) {
    path.segments.push_back({d, unitcell::length_to_density(d, prev, r.curve[i].density), 1});
    prev = r.curve[i].density;
  }
  unitcell::UnitCellOptions uo;
  uo.radius = R;
  const auto c = unitcell::compact<double>(uo, path, make_law_model(law_of(k), lead));
  std::vector<double> s{0.0};
  for (std::size_t i = 1; i < c.points.size(); ++i) s.push_back(c.points[i].stress[2]);
  return s;
}

CompactionOptions quick(Loading load, double rho_max) {
  CompactionOptions o;
  o.loading = load;
  o.rho_max = rho_max;
  o.strain_per_step = 2e-5;
  o.output_drho = 0.02;
  o.progress_seconds = 0;
  return o;
}
}  // namespace

TEST_CASE("One sphere in a periodic cell or between six walls is the unit cell", "[dem]") {
  for (bool periodic : {true, false})
    for (auto k : {laws::LawKind::storakers, laws::LawKind::harthong})
      for (Loading load : {Loading::isostatic, Loading::die}) {
        const auto r = run_compaction(lattice(1, periodic), lead, law_of(k), quick(load, 0.9));
        REQUIRE(r.reached_target);
        const auto ref = unit_cell_szz(r, k, load);
        for (std::size_t i = 2; i < r.curve.size(); ++i) {
          INFO((periodic ? "periodic " : "walls ") << laws::law_info(k).name << " rho "
                                                   << r.curve[i].density);
          CHECK(r.curve[i].love_weber[2] == Approx(ref[i]).epsilon(5e-3));
          if (!periodic) CHECK(r.curve[i].wall_stress[5] == Approx(ref[i]).epsilon(5e-3));
        }
      }
}
