// Hooke linear spring: the kernel, its row in the registry, and the same law in the unit cell
// and the DEM, each against the closed form F = E* R* delta.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "dem/engine/engine.hpp"
#include "dem/laws/registry.hpp"
#include "unitcell/unit_cell.hpp"

using namespace densa;

namespace {
const double R = 0.15e-3;
const Material lead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "test"};
// E* of two equal spheres, typed out: E / (2 (1 - nu^2)).
const double e_star = 16e9 / (2 * (1 - 0.44 * 0.44));

// Simple-cubic cell of edge L: three contacts of overlap 2R - L and reduced radius R/2, each
// stress component F / L^2 (Love-Weber, one contact per axis).
double sc_stress(double edge) { return e_star * (R / 2) * (2 * R - edge) / (edge * edge); }
double sc_edge(double rho) { return std::cbrt(4.0 / 3.0 * std::numbers::pi * R * R * R / rho); }

LawOptions hooke() {
  LawOptions o;
  o.kind = laws::kind_of<laws::Hooke>;
  return o;
}
}  // namespace

TEST_CASE("Hooke: F = E* R* delta, no force apart", "[laws][hooke]") {
  const laws::HookeParams<double> p{2e9};
  const auto o = laws::hooke(1e-6, 5e-5, p);
  CHECK(o.force == Approx(2e9 * 5e-5 * 1e-6).epsilon(1e-14));
  CHECK(o.stiffness == Approx(2e9 * 5e-5).epsilon(1e-14));
  CHECK(o.critical_stiffness == o.stiffness);
  CHECK(laws::hooke(-1e-7, 5e-5, p).force == 0.0);
  CHECK(laws::hooke(0.0, 5e-5, p).stiffness == 0.0);
}

TEST_CASE("Hooke is a row of the registry, mixed from the material", "[laws][hooke]") {
  REQUIRE(laws::law_from_name("hooke") == laws::kind_of<laws::Hooke>);
  CHECK_THAT(laws::law_names(), Catch::Contains("hooke"));
  CHECK_FALSE(laws::law_info(laws::kind_of<laws::Hooke>).reads_rho);
  const auto model = make_law_model(hooke(), lead);
  CHECK(std::get<laws::HookeParams<double>>(model).e_star == Approx(e_star).epsilon(1e-14));
}

TEST_CASE("Hooke in the unit cell and in the DEM gives the simple-cubic closed form", "[laws][hooke]") {
  const double touching = std::numbers::pi / 6;
  const auto path = unitcell::monotone_path(PathKind::isostatic, touching, 0.6, 20);
  unitcell::UnitCellOptions uo;
  uo.radius = R;
  const auto uc = unitcell::compact<double>(uo, path, make_law_model(hooke(), lead));
  for (const auto& pt : uc.points)
    for (int a = 0; a < 3; ++a)
      CHECK(pt.stress[a] == Approx(sc_stress(sc_edge(pt.rho))).epsilon(1e-12).margin(1e-6));

  // One sphere in a periodic cube, quasi-static: the Love-Weber stress is the closed form.
  Packing p;
  p.centres = {Eigen::Vector3d::Constant(R)};
  p.radii = {R};
  p.hi = Eigen::Vector3d::Constant(2 * R);
  p.periodic = {true, true, true};
  engine::CompactionOptions o;
  o.rho_max = 0.6;
  o.strain_per_step = 2e-5;
  o.output_drho = 0.01;
  o.progress_seconds = 0;
  const auto r = engine::run_compaction(p, lead, hooke(), o);
  REQUIRE(r.reached_target);
  REQUIRE(r.curve.size() > 5);
  for (const auto& m : r.curve)
    if (m.density > 0.54) {
      INFO("rho " << m.density);
      CHECK(m.love_weber[2] == Approx(sc_stress(sc_edge(m.density))).epsilon(5e-3));
    }
}

TEST_CASE("Hooke's own parameter kn: one stiffness for every contact, checked and recorded",
          "[laws][hooke]") {
  LawOptions law = hooke();
  law.parameters = {{"kn", 1e5}};
  REQUIRE_NOTHROW(law.validate());
  const auto p = std::get<laws::HookeParams<double>>(make_law_model(law, lead));
  CHECK(laws::hooke(2e-6, 5e-5, p).force == Approx(1e5 * 2e-6).epsilon(1e-14));
  CHECK(laws::hooke(2e-6, 7e-5, p).stiffness == Approx(1e5).epsilon(1e-14));  // not E* R*
  // It is in the provenance and the checkpoint key, given or default.
  auto has = [](const laws::Description& d, const std::string& name, const std::string& value) {
    for (const auto& [n, v] : d)
      if (n == name && v == value) return true;
    return false;
  };
  CHECK(has(law.describe(lead), "parameter.kn", "100000"));
  CHECK(has(hooke().key(lead), "parameter.kn", "0"));
  // Unknown names and values outside the range are refused, naming the law and the range.
  law.parameters = {{"kt", 1.0}};
  CHECK_THROWS_WITH(law.validate(), Catch::Contains("law hooke has no parameter 'kt'") &&
                                        Catch::Contains("its parameters: kn"));
  law.parameters = {{"kn", -1.0}};
  CHECK_THROWS_WITH(law.validate(), Catch::Contains("kn = -1 is outside the allowed range [0, "));
  LawOptions other;  // Harthong has none of its own
  other.parameters = {{"kn", 1.0}};
  CHECK_THROWS_WITH(other.validate(), Catch::Contains("its parameters: none"));
}
