// Integrity of a run's inputs and outputs: a resume with any other input is refused naming what
// differs; Harthong coefficients with S < 0 are refused; contacts at the rho cap are counted.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dem/engine/engine.hpp"
#include "dem/common/error.hpp"

using namespace densa;
using namespace densa::engine;

namespace {
const double R = 0.15e-3;
const Material lead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "test"};

CompactionOptions quick(double rho_max) {
  CompactionOptions o;
  o.rho_max = rho_max;
  o.strain_per_step = 2e-5;
  o.output_drho = 0.02;
  o.progress_seconds = 0;
  return o;
}

LawOptions published_harthong() {
  LawOptions law;
  law.coeffs = laws::HarthongCoeffs<double>::from_m(lead.m);
  return law;
}

struct Inputs {
  Packing packing;
  Material mat;
  LawOptions law;
  CompactionOptions opt;
};

// S typed out from the formula (harthong.hpp), on a grid: an independent minimum.
double s_on_grid(const laws::HarthongCoeffs<double>& c, double rho_cap) {
  double s_min = INFINITY;
  for (int ix = 0; ix <= 2000; ++ix)
    for (int ir = 0; ir <= 200; ++ir) {
      const double x = ix / 2000.0, rho = rho_cap * ir / 200.0;
      const double excess = std::max(0.0, rho - c.rho0);
      const double s = c.a1 * std::exp(c.b1 * x) + c.a2 * std::exp(-c.b2 * x) +
                       c.a3 * excess * excess / (1 - rho);
      s_min = std::min(s_min, s);
    }
  return s_min;
}
}  // namespace

TEST_CASE("A resume with any other input is refused, naming what differs", "[dem][checkpoint]") {
  PackOptions po;
  po.count = 32;
  po.radius = R;
  po.seed = 2;
  Inputs base{random_packing(po), lead, published_harthong(), quick(0.7)};
  base.opt.checkpoint =
      (std::filesystem::temp_directory_path() / "densa_test_integrity_checkpoint.bin").string();
  std::filesystem::remove(base.opt.checkpoint);
  base.opt.max_steps = 300;
  const auto first = run_compaction(base.packing, base.mat, base.law, base.opt);
  REQUIRE_FALSE(first.reached_target);
  REQUIRE(std::filesystem::exists(base.opt.checkpoint));
  base.opt.resume = true;
  base.opt.max_steps = 400;  // a budget, not an input: the same run continues
  CHECK(run_compaction(base.packing, base.mat, base.law, base.opt).resumed_from_step == 300);

  using Change = std::function<void(Inputs&)>;
  auto coeff = [](double laws::HarthongCoeffs<double>::*field) {
    return [field](Inputs& in) { (*in.law.coeffs).*field *= 1.5; };
  };
  // (what is changed, the key line the refusal must name)
  const std::vector<std::pair<Change, std::string>> law_and_material{
      {coeff(&laws::HarthongCoeffs<double>::a1), "law.coefficients"},
      {coeff(&laws::HarthongCoeffs<double>::a2), "law.coefficients"},  // the case once accepted
      {coeff(&laws::HarthongCoeffs<double>::a3), "law.coefficients"},
      {coeff(&laws::HarthongCoeffs<double>::b1), "law.coefficients"},
      {coeff(&laws::HarthongCoeffs<double>::b2), "law.coefficients"},
      {[](Inputs& in) { in.law.coeffs->rho0 = 0.55; }, "law.rho0"},
      {[](Inputs& in) { in.law.m_formula = laws::MFormula<double>{}; }, "law.m_formula"},
      {[](Inputs& in) { in.law.h_convention = laws::HConvention::full_overlap; }, "law.h_convention"},
      {[](Inputs& in) { in.law.rho_cap = 0.99; }, "law.rho_cap"},
      {[](Inputs& in) { in.law.kind = laws::kind_of<laws::Storakers>; }, "law.law"},
      {[](Inputs& in) { in.mat.sigma0 *= 1.01; }, "material.sigma0"},
      {[](Inputs& in) { in.mat.m = 4.0; }, "material.m"},
      {[](Inputs& in) { in.mat.young *= 1.01; }, "material.E"},
      {[](Inputs& in) { in.mat.poisson = 0.4; }, "material.nu"},
      {[](Inputs& in) { in.mat.density *= 1.01; }, "material.density"},
      {[](Inputs& in) { in.packing.centres[5].x() += 1e-9; }, "packing.hash"},
      {[](Inputs& in) { in.packing.radii[7] *= 1.0001; }, "packing.hash"},
  };
  // Every compaction option that changes a result.
  const std::vector<std::pair<Change, std::string>> options{
      {[](Inputs& in) { in.opt.loading = PathKind::die; }, "option.loading"},
      {[](Inputs& in) {
         in.opt.loading = PathKind::die;
         in.opt.single_action = true;
       },
       "option.single_action"},  // named beside option.loading
      {[](Inputs& in) { in.opt.rho_max = 0.72; }, "option.rho_max"},
      {[](Inputs& in) { in.opt.servo = true; }, "option.servo"},
      {[](Inputs& in) { in.opt.servo_gain = 5; }, "option.servo_gain"},
      {[](Inputs& in) { in.opt.stress_max = 1e8; }, "option.stress_max"},
      {[](Inputs& in) {
         in.opt.loading = PathKind::die;
         in.opt.punch_stress_max = 1e8;
       },
       "option.punch_stress_max"},
      {[](Inputs& in) {
         in.opt.loading = PathKind::die;
         in.opt.cycle = true;
       },
       "option.cycle"},
      {[](Inputs& in) { in.opt.hold_steps = 100; }, "option.hold_steps"},
      {[](Inputs& in) { in.opt.release_fraction = 0.01; }, "option.release_fraction"},
      {[](Inputs& in) { in.opt.cycle_output_steps = 10; }, "option.cycle_output_steps"},
      {[](Inputs& in) { in.opt.strain_per_step = 1e-5; }, "option.strain_per_step"},
      {[](Inputs& in) { in.opt.dt_safety = 0.2; }, "option.dt_safety"},
      {[](Inputs& in) { in.opt.fixed_dt = 1e-9; }, "option.fixed_dt"},
      {[](Inputs& in) { in.opt.local_damping = 0.5; }, "option.local_damping"},
      {[](Inputs& in) { in.opt.viscous_damping = 0.1; }, "option.viscous_damping"},
      {[](Inputs& in) { in.opt.mass_scale = 2; }, "option.mass_scale"},
      {[](Inputs& in) { in.opt.skin = 0.3; }, "option.skin"},
      {[](Inputs& in) { in.opt.friction = 0.3; }, "option.friction"},
      {[](Inputs& in) { in.opt.wall_friction = 0.3; }, "option.wall_friction"},
      {[](Inputs& in) { in.opt.punch_friction = 0.3; }, "option.punch_friction"},
      {[](Inputs& in) { in.opt.voronoi_displacement = 0.2; }, "option.voronoi_displacement"},
      {[](Inputs& in) { in.opt.voronoi_volume = 0.02; }, "option.voronoi_volume"},
      {[](Inputs& in) { in.opt.voronoi_predict = false; }, "option.voronoi_predict"},
      {[](Inputs& in) { in.opt.voronoi_every = 100; }, "option.voronoi_every"},
      {[](Inputs& in) { in.opt.voronoi_skip_below_rho0 = false; }, "option.voronoi_skip_below_rho0"},
      {[](Inputs& in) { in.opt.voronoi_backend = voronoi::Backend::cgal; }, "option.voronoi_backend"},
      {[](Inputs& in) { in.opt.output_drho = 0.01; }, "option.output_drho"},
      {[](Inputs& in) { in.opt.threads = 2; }, "option.threads"},
      {[](Inputs& in) { in.opt.sort_particles = false; }, "option.sort_particles"},
  };
  // An option added to CompactionOptions::describe() without a change here fails this test.
  CHECK(options.size() == base.opt.describe().size());
  for (const auto* list : {&law_and_material, &options})
    for (const auto& [change, name] : *list) {
      Inputs in = base;
      change(in);
      INFO("changed: " << name);
      CHECK_THROWS_WITH(run_compaction(in.packing, in.mat, in.law, in.opt),
                        Catch::Contains("other inputs") && Catch::Contains(name + ": checkpoint"));
    }
  std::filesystem::remove(base.opt.checkpoint);
}

TEST_CASE("The smallest Harthong S over the law's domain matches a grid search", "[laws][harthong]") {
  const std::vector<laws::HarthongCoeffs<double>> cases{
      laws::HarthongCoeffs<double>::from_m(4.17),
      {-0.2, 4.7, 13.2, 1.96, 8.0, 0.52},   // a1 < 0: negative at large h/R
      {0.8, -1.5, 13.2, 1.96, 8.0, 0.52},   // a2 < 0: negative at h = 0
      {0.8, 4.7, -2.0, 1.96, 8.0, 0.52},    // a3 < 0: negative near the cap
      {2.0, -1.9, 0.0, 0.5, 3.0, 0.52},     // interior minimum of the exponentials
  };
  for (const auto& c : cases) {
    const auto m = laws::harthong_s_minimum(c, 0.999);
    INFO("a1 " << c.a1 << " a2 " << c.a2 << " a3 " << c.a3 << ": S_min " << m.s << " at h/R "
               << m.h_over_r << " rho " << m.rho);
    // The analytic minimum is at most the grid's (it is the true minimum) and close to it.
    CHECK(m.s <= s_on_grid(c, 0.999) + 1e-12);
    CHECK(m.s == Approx(s_on_grid(c, 0.999)).margin(2e-3 * (1 + std::abs(m.s))));
  }
}

TEST_CASE("Harthong coefficients with S < 0 in the law's domain are refused", "[laws][harthong]") {
  LawOptions law;
  law.coeffs = laws::HarthongCoeffs<double>{0.8, -1.5, 13.2, 1.96, 8.0, 0.52};
  law.coeffs_source = "file bad.json";
  CHECK_THROWS_WITH(law.validate(), Catch::Contains("bad.json") && Catch::Contains("negative: a2") &&
                                        Catch::Contains("h/R = 0") && Catch::Contains("rho ="));
  // An m-formula is checked for the material's m, where it is used.
  LawOptions family;
  family.coeffs = laws::HarthongCoeffs<double>::from_m(4.17);
  family.m_formula = laws::MFormula<double>{};
  family.m_formula->k[1] = 2.0;  // a1 = 0.97 - 2/m < 0 for m < 2.06
  CHECK_NOTHROW(family.validate());
  CHECK_NOTHROW(make_law_model(family, lead));  // m = 4.17: a1 = 0.49
  Material soft = lead;
  soft.m = 1.5;
  CHECK_THROWS_WITH(make_law_model(family, soft),
                    Catch::Contains("for m = 1.5") && Catch::Contains("negative: a1"));
}

TEST_CASE("Contacts that read rho at the cap are counted in the result and the curve", "[dem]") {
  // One sphere in a periodic cube: its power cell is the box, so the rho every contact reads
  // is the cell's density; its three contacts (the +x, +y, +z images) read the cap from
  // rho_cap on, and none below.
  Packing p;
  p.centres = {Eigen::Vector3d::Constant(R)};
  p.radii = {R};
  p.hi = Eigen::Vector3d::Constant(2 * R);
  p.periodic = {true, true, true};
  LawOptions law;
  law.rho_cap = 0.85;
  CompactionOptions o = quick(0.9);
  o.output_drho = 0.005;
  const auto r = run_compaction(p, lead, law, o);
  REQUIRE(r.reached_target);
  CHECK(r.rho_cap_steps > 0);
  CHECK(r.rho_cap_contacts_max == 3);
  int below = 0, above = 0;
  for (const auto& m : r.curve) {
    if (m.density < 0.85 - 2e-3) {
      CHECK(m.contacts_at_rho_cap == 0);
      ++below;
    } else if (m.density > 0.85 + 2e-3) {
      CHECK(m.contacts_at_rho_cap == 3);
      ++above;
    }
  }
  CHECK(below > 5);
  CHECK(above > 3);
  const auto& first = *std::find_if(r.curve.begin(), r.curve.end(),
                                    [](const Measurement& m) { return m.contacts_at_rho_cap > 0; });
  CHECK(first.density == Approx(0.85).margin(6e-3));
  // Below the cap nothing is reported.
  law.rho_cap = 0.999;
  const auto clean = run_compaction(p, lead, law, o);
  CHECK(clean.rho_cap_steps == 0);
  CHECK(clean.rho_cap_first_step == -1);
}
