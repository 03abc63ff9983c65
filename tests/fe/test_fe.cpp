// FE reference generator: the CalculiX .dat parser on stored output, the deck, and a coarse
// real run against Storåkers (where ccx is missing: a failure when CI is set, NOT RUN elsewhere).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/common/error.hpp"
#include "dem/laws/storakers.hpp"
#include "support/dependency.hpp"
#include "unitcell/fe/fe_reference.hpp"

using namespace densa;

namespace {
Material lead() { return {"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "test"}; }
}  // namespace

TEST_CASE("The CalculiX .dat parser reads the total reaction of each set", "[fe]") {
  std::ifstream in(std::string(DENSA_TEST_DATA) + "/ccx_iso_excerpt.dat");
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const auto t = unitcell::fe::parse_ccx_dat(ss.str());
  REQUIRE(t.size() == 9);
  CHECK(t[0].set == "BX");
  CHECK(t[0].time == Approx(0.002));
  CHECK(t[0].f[0] == Approx(-6.825955e-04));
  CHECK(t[2].set == "BZ");
  CHECK(t[2].f[2] == Approx(-8.186913e-04));
  CHECK(t[8].time == Approx(0.007));
  CHECK(t[8].f[2] == Approx(-1.728548e-03));
  CHECK_THROWS_AS(unitcell::fe::parse_ccx_dat(" total force (fx,fy,fz) for set BX and time  0.1E+00\n\n x\n"),
                  InputError);
}

TEST_CASE("FE options are validated", "[fe]") {
  unitcell::fe::FeOptions o;
  o.material = lead();
  CHECK_NOTHROW(o.validate());
  o.rho_max = 0.5;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("rho-max = 0.5 is outside the allowed range"));
  o.rho_max = 0.999;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("0.995"));
  o.rho_max = 0.9;
  o.material.m = 0.0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("m = 0"));
  o.material = lead();
  o.mesh_fraction = 2.0;
  CHECK_THROWS_AS(o.validate(), InputError);
}

TEST_CASE("A coarse FE unit cell approaches Storakers at small indentation", "[fe][ccx]") {
  // Fails in CI, reports NOT RUN elsewhere: a missing ccx must not look like a pass.
  if (!test::require_dependency(std::system("command -v ccx >/dev/null 2>&1") == 0,
                                "ccx (CalculiX) on PATH, which the FE integration test runs",
                                "sudo apt-get install calculix-ccx (or scripts/install-deps)"))
    return;
  unitcell::fe::FeOptions o;
  o.material = lead();
  o.rho_max = 0.545;
  o.mesh_fraction = 0.25;
  o.max_increment = 0.1;
  o.initial_increment = 0.05;
  o.work_dir = (std::filesystem::temp_directory_path() / "densa_test_fe").string();
  o.mesher = DENSA_MESH_BIN;  // the test binary is not next to densa-mesh
  std::filesystem::remove_all(o.work_dir);  // a real run, not the cache
  const auto r = unitcell::fe::run_fe_reference(o, false);
  REQUIRE(r.completed);
  REQUIRE_FALSE(r.from_cache);
  const auto& last = r.increments.back();
  CHECK(last.rho == Approx(0.545).epsilon(1e-9));
  // Face displacement u at the end, and Storakers for the mirror pair (delta = 2u, R* = R/2).
  const double R = 0.15e-3, L = std::cbrt(4.0 / 3.0 * M_PI * R * R * R / 0.545);
  const double fs = laws::storakers_loading_force(2 * (R - L / 2), R / 2, 20.5e6, 4.17);
  CHECK(last.fz / fs == Approx(1.0).margin(0.25));
  CHECK(last.fx == Approx(last.fz).epsilon(0.03));  // isostatic: the faces agree
  const auto c = unitcell::fe::fe_curve(r, o, {{"tool", "test"}});
  CHECK(c.find_meta("converged_to_rho").has_value());
  CHECK(c.find_meta("solver")->find("CalculiX") != std::string::npos);
  // Same inputs again: the finished run is reused.
  CHECK(unitcell::fe::run_fe_reference(o, false).from_cache);
}
