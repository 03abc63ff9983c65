// unitcell::lattice_block against closed forms: basis x n^3 spheres, every sphere touching its
// nearest neighbours (6 SC, 8 BCC, 12 FCC) exactly at 2R, and the touching solid fraction.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "dem/common/error.hpp"
#include "unitcell/lattice.hpp"

using densa::unitcell::Lattice;

namespace {
struct ClosedForm {
  Lattice kind;
  int basis, coordination;
  double density;
};
const ClosedForm kForms[] = {{Lattice::sc, 1, 6, std::numbers::pi / 6},
                             {Lattice::bcc, 2, 8, std::numbers::pi * std::sqrt(3.0) / 8},
                             {Lattice::fcc, 4, 12, std::numbers::pi / (3 * std::sqrt(2.0))}};
}  // namespace

TEST_CASE("lattice_block: sphere count, touching neighbours and density", "[unitcell][lattice]") {
  const double r = 0.15e-3;
  for (const auto& f : kForms)
    for (int n : {1, 2, 3}) {
      const auto b = densa::unitcell::lattice_block(f.kind, n, r);
      INFO(densa::unitcell::lattice_info(f.kind).name << " n = " << n);
      REQUIRE(b.centres.size() == static_cast<std::size_t>(f.basis * n * n * n));
      CHECK(b.radius == r);
      const double volume = static_cast<double>(b.centres.size()) * 4.0 / 3.0 * std::numbers::pi * r * r * r;
      CHECK(volume / std::pow(b.edge, 3) == Approx(f.density).epsilon(1e-12));
      CHECK(volume / std::pow(b.edge, 3) ==
            Approx(densa::unitcell::lattice_info(f.kind).touching_density()).epsilon(1e-12));
      for (std::size_t i = 0; i < b.centres.size(); ++i) {
        const auto& x = b.centres[i];
        CHECK((x.array() > 0.0).all());
        CHECK((x.array() < b.edge).all());
        // Every periodic image of every sphere within one box shift (the nearest shell is
        // closer than the box edge for n >= 1).
        double nearest = INFINITY;
        int at_contact = 0;
        for (std::size_t j = 0; j < b.centres.size(); ++j)
          for (int sx = -1; sx <= 1; ++sx)
            for (int sy = -1; sy <= 1; ++sy)
              for (int sz = -1; sz <= 1; ++sz) {
                if (i == j && sx == 0 && sy == 0 && sz == 0) continue;
                const Eigen::Vector3d shift(sx * b.edge, sy * b.edge, sz * b.edge);
                const double d = (b.centres[j] + shift - x).norm();
                nearest = std::min(nearest, d);
                if (std::abs(d - 2 * r) < 1e-12 * r) ++at_contact;
              }
        CHECK(nearest == Approx(2 * r).epsilon(1e-12));
        CHECK(at_contact == f.coordination);
      }
    }
}

TEST_CASE("lattice_block rejects a bad cell count or radius", "[unitcell][lattice]") {
  CHECK_THROWS_WITH(densa::unitcell::lattice_block(Lattice::sc, 0, 1.0),
                    Catch::Contains("cells = 0 must be >= 1"));
  CHECK_THROWS_WITH(densa::unitcell::lattice_block(Lattice::fcc, 2, -1.0),
                    Catch::Contains("radius = -1 must be in (0, inf)"));
}
