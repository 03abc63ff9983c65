// densa calibrate: the material checks against the documented formula, and a tiny calibration
// (coarse meshes, low densities) end to end: its report, the materials file the other commands
// read, and a second run that resumes what an interrupted one left (ccx needed: a failure in CI
// when it is missing, NOT RUN elsewhere).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/calibrate/calibrate.hpp"
#include "apps/common_options.hpp"
#include "apps/validate/pipeline.hpp"
#include "dem/engine/engine.hpp"
#include "dem/io/coeffs_file.hpp"
#include "dem/io/material_db.hpp"
#include "dem/io/packing_file.hpp"
#include "support/dependency.hpp"
#include "support/files.hpp"

using namespace densa;
namespace fs = std::filesystem;
namespace cal = densa::apps::calibrate;

namespace {

Material aluminium_like() {  // the material of issue #15
  return {"alu", 180e6, 4.5, 70e9, 0.33, 2700.0, "test"};
}

// E / sigma0 where the fully plastic contact radius 40 Y / E* (Johnson sec. 6.5, Y = E eps_y,
// eps_y = (sigma0/E)^(m/(m-1)), E* = E / (2 (1 - nu^2))) equals the element size f R, solved
// here by bisection on the defining equation rather than by the code's closed form.
double smallest_ratio(double m, double nu, double f) {
  double lo = 1.0, hi = 1e6;
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    const double eps_y = std::pow(1.0 / mid, m / (m - 1));
    const double e_star_over_e = 1.0 / (2 * (1 - nu * nu));
    (40.0 * eps_y / e_star_over_e > f ? lo : hi) = mid;
  }
  return hi;
}


}  // namespace

TEST_CASE("calibrate refuses materials the FE unit cell cannot calibrate, with the reason", "[calibrate]") {
  const double f = 1.0 / 6;
  CHECK_NOTHROW(cal::check_material(aluminium_like(), f));
  for (const char* name : {"lead", "copper"})
    CHECK_NOTHROW(cal::check_material(io::load_material(name, io::default_materials_path()), f));
  auto m = aluminium_like();
  m.poisson = 0.5;
  CHECK_THROWS_WITH(cal::check_material(m, f), Catch::Contains("nu = 0.5"));
  m.poisson = 0.0;
  CHECK_THROWS_WITH(cal::check_material(m, f), Catch::Contains("outside (0, 0.5)"));
  m = aluminium_like();
  m.m = 1.0;
  CHECK_THROWS_WITH(cal::check_material(m, f), Catch::Contains("m = 1 must be > 1"));
  m.m = 0.8;
  CHECK_THROWS_WITH(cal::check_material(m, f), Catch::Contains("m = 0.8"));
  // E / sigma0 on both sides of the limit, for two exponents and two meshes.
  for (double mm : {2.0, 4.5})
    for (double frac : {1.0 / 6, 0.25}) {
      const double limit = smallest_ratio(mm, 0.33, frac);
      m = aluminium_like();
      m.m = mm;
      m.young = m.sigma0 * limit * 1.01;
      CHECK_NOTHROW(cal::check_material(m, frac));
      m.young = m.sigma0 * limit * 0.99;
      CHECK_THROWS_WITH(cal::check_material(m, frac), Catch::Contains("below the elastic-plastic range"));
    }
}

TEST_CASE("A tiny calibration writes its report and materials file and resumes an interrupted run",
          "[calibrate][ccx]") {
  if (!test::require_dependency(std::system("command -v ccx >/dev/null 2>&1") == 0,
                                "ccx (CalculiX) on PATH, which densa calibrate runs",
                                "sudo apt-get install calculix-ccx (or scripts/install-deps)"))
    return;
  const fs::path dir = fs::temp_directory_path() / "densa_test_calibrate";
  fs::remove_all(dir);
  cal::CalibrateOptions opt;
  opt.material = aluminium_like();
  opt.name = "alu";
  opt.out = (dir / "out").string();
  opt.work_dir = (dir / "fe-work").string();
  opt.mesher = DENSA_MESH_BIN;
  opt.fe_rho_max = 0.7;
  opt.mesh_fraction = 1.0 / 3;
  opt.study_fraction = 0.5;
  opt.max_increment = 0.05;
  opt.jobs = 2;
  opt.threads = 1;
  opt.seeds = 1;
  opt.multistart = 1;
  const auto r1 = cal::run_calibration(opt);
  cal::write_report(r1);

  // The report and its parts.
  const std::string md = test::read_text(fs::path(opt.out) / "report.md");
  for (const char* s : {"## Verdict", "## 1. FE references", "## 2. Fit", "How far to trust it",
                        "## 3. Unit-cell check", "## 4. DEM check", "densa fe-reference", "densa fit",
                        "densa compact"})
    CHECK_THAT(md, Catch::Contains(s));
  REQUIRE(r1.fe.size() == 2);
  for (const auto& c : r1.fe) {
    REQUIRE(c.study.coarse);
    CHECK(c.study.result.increments.back().rho > 0.69);
    CHECK(std::isfinite(c.study.mesh_difference));
    CHECK(fs::exists(c.file));
  }
  CHECK_FALSE(r1.trust.empty());
  REQUIRE(r1.dem.size() == 2);

  // The materials file holds the material and the coefficients of coeffs.json, to the bit.
  const Material back = io::load_material("alu", r1.materials_file);
  CHECK(back.sigma0 == opt.material.sigma0);
  CHECK(back.m == opt.material.m);
  CHECK(back.young == opt.material.young);
  CHECK(back.poisson == opt.material.poisson);
  CHECK(back.density == opt.material.density);
  const auto in_file = io::load_material_coeffs("alu", r1.materials_file);
  REQUIRE(in_file);
  const auto json = io::read_coeffs_file(r1.coeffs_file);
  for (auto [a, b] : {std::pair{in_file->coeffs.a1, json.coeffs.a1}, {in_file->coeffs.a2, json.coeffs.a2},
                      {in_file->coeffs.a3, json.coeffs.a3}, {in_file->coeffs.b1, json.coeffs.b1},
                      {in_file->coeffs.b2, json.coeffs.b2}, {in_file->coeffs.rho0, json.coeffs.rho0}})
    CHECK(a == b);

  // Another command reading that file runs the fitted law: the DEM check's die run again, with
  // the law as `densa compact --materials FILE --material alu --law harthong` resolves it.
  apps::MaterialArgs ma;
  ma.name = "alu";
  ma.file = r1.materials_file;
  apps::LawArgs la;
  const LawOptions law = apps::resolve_law(la, &ma);
  REQUIRE(law.coeffs);
  CHECK(law.coeffs->a2 == json.coeffs.a2);
  CHECK_THAT(law.coeffs_source, Catch::Contains("[alu.harthong]"));
  engine::CompactionOptions o;
  o.loading = PathKind::die;
  o.rho_max = r1.options.dem_rho_max;
  o.strain_per_step = opt.strain_per_step;
  o.progress_seconds = 0;
  const auto again = engine::run_compaction(io::read_packing_file(r1.dem[1].packing_file),
                                            apps::resolve_material(ma), law, o);
  const auto curve = apps::validate::dem_curve(again);
  REQUIRE(r1.dem[1].path == "die");
  CHECK(curve.szz_wall == r1.dem[1].curve.szz_wall);

  // An interrupted run: the die's mesh-study solve was killed (no finished marker) and the DEM
  // check of the die never recorded. The next run redoes exactly those and gets the same numbers.
  fs::remove(fs::path(r1.fe[1].study.coarse->work_dir) / "finished");
  const fs::path state = fs::path(opt.out) / "state.json";
  auto j = nlohmann::json::parse(test::read_text(state));
  std::string die_key;
  for (const auto& [k, v] : j.items())
    if (k.rfind("dem ", 0) == 0 && k.find("loading=die") != std::string::npos) die_key = k;
  REQUIRE_FALSE(die_key.empty());
  j.erase(die_key);
  std::ofstream(state) << j.dump();
  const auto r2 = cal::run_calibration(opt);
  CHECK(r2.fe[0].study.result.from_cache);
  CHECK(r2.fe[0].study.coarse->from_cache);
  CHECK(r2.fe[1].study.result.from_cache);
  CHECK_FALSE(r2.fe[1].study.coarse->from_cache);
  CHECK(r2.fe[1].study.mesh_difference == r1.fe[1].study.mesh_difference);
  CHECK(r2.fit.x == r1.fit.x);
  CHECK(r2.dem[0].reused);
  CHECK_FALSE(r2.dem[1].reused);
  CHECK(r2.dem[1].curve.szz_wall == r1.dem[1].curve.szz_wall);

  // The same inputs a third time: every stage reused.
  const auto r3 = cal::run_calibration(opt);
  for (const auto& s : r3.stages)
    if (s.stage != "fit") CHECK(s.reused);
}
