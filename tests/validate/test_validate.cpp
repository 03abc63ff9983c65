// The validate pipeline's pieces that need no DEM run: which FE reference each comparison uses
// (by metadata, in any order), its options' checks, and the markdown of a hand-built report.
#include <catch2/catch.hpp>
#include <cmath>

#include "apps/validate/options.hpp"
#include "apps/validate/pipeline.hpp"
#include "apps/validate/references.hpp"
#include "apps/validate/render.hpp"
#include "dem/common/error.hpp"

namespace v = densa::apps::validate;
using densa::unitcell::Lattice;
using densa::PathKind;
namespace engine = densa::engine;

namespace {
densa::fit::ReferenceCurve curve(const std::string& file, const std::string& material,
                                 PathKind path, Lattice lattice = Lattice::sc) {
  densa::fit::ReferenceCurve c;
  c.file = file;
  c.material.name = material;
  c.path = path;
  c.lattice = lattice;
  return c;
}
}  // namespace

TEST_CASE("references are chosen by their path, in either order", "[validate]") {
  const auto iso = curve("lead_iso.csv", "lead", PathKind::isostatic);
  const auto die = curve("lead_die.csv", "lead", PathKind::die);
  const auto bcc = curve("lead_bcc_iso.csv", "lead", PathKind::isostatic, Lattice::bcc);
  const auto a = v::select_references({iso, die}, "lead");
  CHECK(a.isostatic == 0);
  CHECK(a.die == 1);
  const auto b = v::select_references({die, iso}, "lead");
  CHECK(b.isostatic == 1);
  CHECK(b.die == 0);
  // A curve of another lattice may be given (the fit uses it) but is not compared with.
  const auto c = v::select_references({bcc, die, iso}, "lead");
  CHECK(c.isostatic == 2);
  CHECK(c.die == 1);
}

TEST_CASE("references are fitted in one order whatever the order given", "[validate]") {
  const auto iso = curve("z_iso.csv", "lead", PathKind::isostatic);
  const auto die = curve("a_die.csv", "lead", PathKind::die);
  const auto bcc = curve("b_bcc_iso.csv", "lead", PathKind::isostatic, Lattice::bcc);
  for (auto given : {std::vector{die, bcc, iso}, std::vector{bcc, iso, die}, std::vector{iso, die, bcc}}) {
    v::sort_references(given);
    REQUIRE(given.size() == 3);
    CHECK(given[0].file == "z_iso.csv");  // sc before bcc, isostatic before die
    CHECK(given[1].file == "a_die.csv");
    CHECK(given[2].file == "b_bcc_iso.csv");
  }
}

TEST_CASE("a missing, doubled or foreign reference is an error naming it", "[validate]") {
  const auto iso = curve("lead_iso.csv", "lead", PathKind::isostatic);
  const auto die = curve("lead_die.csv", "lead", PathKind::die);
  const auto bcc_die = curve("lead_bcc_die.csv", "lead", PathKind::die, Lattice::bcc);
  CHECK_THROWS_WITH(v::select_references({iso, bcc_die}, "lead"),
                    Catch::Contains("no die reference curve for 'lead'") &&
                        Catch::Contains("lead_iso.csv, lead_bcc_die.csv"));
  CHECK_THROWS_WITH(v::select_references({die}, "lead"),
                    Catch::Contains("no isostatic reference curve") && Catch::Contains("lead_die.csv"));
  CHECK_THROWS_WITH(v::select_references({}, "lead"), Catch::Contains("files given: none"));
  CHECK_THROWS_WITH(v::select_references({iso, die, curve("other_die.csv", "lead", PathKind::die)}, "lead"),
                    Catch::Contains("two die sc reference curves of 'lead': lead_die.csv and other_die.csv"));
  CHECK_THROWS_WITH(v::select_references({iso, curve("cu_die.csv", "copper", PathKind::die)}, "lead"),
                    Catch::Contains("cu_die.csv: reference curve of material 'copper', not of "
                                    "--material 'lead'"));
}

TEST_CASE("validation options name the bad field and its range", "[validate]") {
  v::ValidationOptions o;
  o.material = {"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "test"};
  o.reference_material = "lead";
  CHECK_NOTHROW(o.validate());
  auto bad = [&](auto change, const std::string& message) {
    auto b = o;
    change(b);
    CHECK_THROWS_WITH(b.validate(), Catch::Contains(message));
  };
  bad([](auto& b) { b.seeds = 0; }, "--seeds = 0 is outside the allowed range [1, inf)");
  bad([](auto& b) { b.radius_mm = -1; }, "--radius-mm = -1 is outside the allowed range (0, inf)");
  bad([](auto& b) { b.rho_max = 1.2; }, "--rho-max = 1.2 is outside the allowed range (0, 1)");
  bad([](auto& b) { b.densities = {0.8, 0.7}; }, "densities must increase (0.8 then 0.7)");
  bad([](auto& b) { b.reference_material.clear(); }, "reference_material (--material) is empty");
  bad([](auto& b) { b.material.m = 0.5; }, "m = 0.5");
}

TEST_CASE("the spread over seeds leaves out the seeds that stopped short", "[validate]") {
  const auto s = v::spread({4.0, NAN, 1.0, 7.0});
  CHECK(s.n == 3);
  CHECK(s.mean == 4.0);
  CHECK(s.min == 1.0);
  CHECK(s.max == 7.0);
  CHECK(v::spread({NAN, NAN}).n == 0);
  CHECK(v::spread({}).n == 0);
}

TEST_CASE("render_markdown puts the report's numbers in its tables", "[validate]") {
  v::ValidationReport r;
  r.material = {"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "handbook"};
  r.provenance = {{"tool", "densa validate"}};
  r.options.count = 32;
  r.options.seeds = 2;
  r.options.densities = {0.8, 0.9};
  v::PathComparison pc;
  pc.path = "isostatic";
  pc.fe_szz_at = {4.5, NAN};
  v::LawOnPath lp;
  lp.law = "harthong-fitted";
  lp.seeds.resize(2);
  lp.spread = {{12.5, 11.25, 13.75, 2}, {}};  // the second density reached by no seed
  lp.steps = 300;
  lp.seconds = 2.4;
  pc.laws.push_back(lp);
  r.paths.push_back(pc);
  r.lattices.push_back({"bcc", 16, 1234, 0.0012, 0.95});
  r.large = v::LargeRun{};
  r.large->count = 4000;
  r.large->laws.push_back({"storakers", {}, {}, {1.5, 2.5, 3.5, NAN}, 777, 12.4});
  r.press = v::PressSection{"harthong-fitted", 0.3, {}};
  v::PressCase press{0.3, {}, 2000, 3.5};
  engine::CycleSummary c1, c2;
  c1.peak_punch_stress = 20e6;
  c2.peak_punch_stress = 30e6;
  c1.peak_bottom_ratio = c2.peak_bottom_ratio = 0.85;
  c1.springback_axial = 0.011;
  c2.springback_axial = 0.013;
  c1.final_density = c2.final_density = 0.8891;
  press.seeds = {c1, c2};
  r.press->cases.push_back(press);
  r.total_seconds = 41.6;
  const auto md = v::render_markdown(r);
  INFO(md);
  CHECK_THAT(md, Catch::Contains("# Densa validation report: lead"));
  CHECK_THAT(md, Catch::Contains("- tool: `densa validate`"));
  CHECK_THAT(md, Catch::Contains("sigma0 = 20.5 MPa, m = 4.17, E = 16 GPa, nu = 0.44 (handbook)"));
  CHECK_THAT(md, Catch::Contains("## 2. DEM: 32 spheres, R = 0.15 mm, 1 mm box, six walls, 2 seeds"));
  CHECK_THAT(md, Catch::Contains("### isostatic\n\n| law | rho 0.8 | rho 0.9 | steps | s |\n"
                                 "|---|---|---|---|---|\n| FE unit cell | 4.50 | - | | |\n"
                                 "| harthong-fitted | 12.50 (11.25-13.75) | - | 150 | 2.4 |\n"));
  CHECK_THAT(md, Catch::Contains("![isostatic](dem_isostatic.png)"));
  CHECK_THAT(md, Catch::Contains("| bcc | 16 | 1234 | 0.120 % | 0.950 |"));
  CHECK_THAT(md, Catch::Contains("## 3b. 4000 spheres, periodic, isostatic, seed 1"));
  CHECK_THAT(md, Catch::Contains("| storakers | 1.50 | 2.50 | 3.50 | - | 777 | 12 |"));
  CHECK_THAT(md, Catch::Contains("## 4. The die as a press: single-action press cycles, harthong-fitted, "
                                 "particle friction 0.3"));
  CHECK_THAT(md, Catch::Contains("| 0.3 | 25.00 (20.00-30.00) | 0.850 (0.850-0.850) | 0.00 (0.00-0.00) | "
                                 "0.00 (0.00-0.00) | 1.20 (1.10-1.30) | 0.000 (0.000-0.000) | "
                                 "0.8891 (0.8891-0.8891) | 1000 | 3.5 |"));
  CHECK_THAT(md, Catch::Contains("Total wall time 42 s."));
}

TEST_CASE("render_markdown gives the die's lateral / axial ratio beside the FE cell's", "[validate]") {
  v::ValidationReport r;
  r.material = {"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "handbook"};
  r.options.densities = {0.8, 0.9};
  v::PathComparison die;
  die.path = "die";
  die.fe_szz_at = {8.0, 16.0};
  die.fe_ratio_at = {0.38, 0.56};
  v::LawOnPath lp;
  lp.law = "storakers";
  lp.seeds.resize(3);
  lp.spread = {{7.0, 6.0, 8.0, 3}, {14.0, 13.0, 15.0, 3}};
  lp.ratio_spread = {{0.41, 0.35, 0.47, 3}, {0.52, 0.5, 0.55, 3}};
  die.laws.push_back(lp);
  r.paths.push_back(die);
  const auto md = v::render_markdown(r);
  INFO(md);
  CHECK_THAT(md, Catch::Contains("| law | rho 0.8 | rho 0.9 |\n|---|---|---|\n"
                                 "| FE unit cell | 0.38 | 0.56 |\n"
                                 "| storakers | 0.41 (0.35-0.47) | 0.52 (0.50-0.55) |\n"));
  // Not for the isostatic path.
  r.paths[0].path = "isostatic";
  CHECK_THAT(v::render_markdown(r), !Catch::Contains("Lateral / axial"));
}
