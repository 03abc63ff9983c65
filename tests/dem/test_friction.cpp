// Friction in the engine: a sphere sliding and a sphere spinning between two punches at the
// Coulomb limit against closed forms, the energy bookkeeping with the friction work, the force
// balance of a frictional die, Janssen's punch stress ratio, and a frictional checkpoint.
#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <vector>

#include "dem/engine/engine.hpp"
#include "dem/engine/janssen.hpp"
#include "dem/common/error.hpp"
#include "support/dem_scenes.hpp"

using namespace densa;
using namespace densa::engine;

namespace {
const double R = test::kPaperRadius;
const Material steel{"test", 200e6, 4.0, 10e9, 0.3, 8000, "test"};
const Material& lead = test::kLead;

LawOptions law_of(laws::LawKind k) {
  LawOptions o;
  o.kind = k;
  return o;
}

// One sphere between two punches 2R apart, away from the die walls (die path: the punches close
// by `strain` a step, the sphere stays midway).
Packing sphere_between_punches() {
  Packing p;
  p.centres.emplace_back(5 * R, 5 * R, R);
  p.radii.push_back(R);
  p.lo.setZero();
  p.hi = Eigen::Vector3d(30 * R, 10 * R, 2 * R);  // room to slide 20 R along x
  return p;
}

// Hertz's force of a sphere on a rigid plane at wall overlap dw (the mirror rule: the pair at
// 2 dw with R* = R/2), typed out from Hertz (1882).
double hertz_wall_force(double dw, const Material& m) {
  if (dw <= 0) return 0.0;
  const double e_star = m.young / (2 * (1 - m.poisson * m.poisson));
  return 4.0 / 3.0 * e_star * std::sqrt(0.5 * R) * std::pow(2 * dw, 1.5);
}

struct Trace {
  std::vector<double> time{0.0};
  std::vector<Eigen::Vector3d> v;
  long stop_at = 0;
  RunHooks hooks() {
    RunHooks h;
    h.observer = [this](long s, double t, const std::vector<Eigen::Vector3d>&,
                        const std::vector<Eigen::Vector3d>& vs, int) {
      time.push_back(t);
      v.push_back(vs[0]);
      return s < stop_at;
    };
    return h;
  }
};

CompactionOptions punch_options(long steps) {
  CompactionOptions o;
  o.loading = PathKind::die;
  o.rho_max = 0.9;
  o.strain_per_step = 1e-7;
  o.local_damping = 0.0;  // the closed forms have no damping
  o.punch_friction = 0.3;
  o.max_steps = steps + 10;
  o.progress_seconds = 0;
  return o;
}
}  // namespace

TEST_CASE("A sphere sliding between two punches decelerates at 2 mu F_n / m and does not spin",
          "[dem][friction]") {
  const long steps = 2000;
  const double v0 = 2.0;  // m/s along x: far above the stick regime
  const CompactionOptions o = punch_options(steps);
  Trace tr;
  tr.stop_at = steps;
  RunHooks h = tr.hooks();
  h.initial_velocity = {Eigen::Vector3d(v0, 0, 0)};
  const auto r = run_compaction(sphere_between_punches(), steel, law_of(laws::kind_of<laws::Hertz>), o, h);
  REQUIRE(tr.v.size() == std::size_t(steps));
  // Semi-implicit Euler: step k's force (punches k strain steps in) acts over dt_k.
  const double m = steel.density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  double v = v0, dv_max = 0.0;
  for (long k = 0; k < steps; ++k) {
    const double gap = R * std::exp(-double(k) * o.strain_per_step);
    v -= 2 * o.punch_friction * hertz_wall_force(R - gap, steel) / m * (tr.time[k + 1] - tr.time[k]);
    dv_max = std::max(dv_max, std::abs(tr.v[k].x() - v));
  }
  INFO("closed form " << v << " m/s, engine " << tr.v.back().x() << " m/s");
  REQUIRE(v > 0.2 * v0);  // still sliding: the Coulomb limit held throughout
  REQUIRE(v < 0.8 * v0);  // and friction took a good share of the speed
  CHECK(dv_max < 1e-4 * (v0 - v));
  CHECK(std::abs(tr.v.back().z()) < 1e-9 * v0);  // the punches stay balanced
  // No spin: the two punches' torques cancel, the kinetic energy is translation only.
  CHECK(r.curve.back().kinetic_energy == Approx(0.5 * m * tr.v.back().squaredNorm()).epsilon(1e-9));
  CHECK(r.curve.back().friction_work > 0);
}

TEST_CASE("A sphere spinning between two punches slows at 2 mu F_n l / I and does not move",
          "[dem][friction]") {
  const long steps = 2000;
  const double w0 = 5.0 / R;  // rad/s about y: the contact points slip at 5 m/s
  const CompactionOptions o = punch_options(steps);
  Trace tr;
  tr.stop_at = steps;
  RunHooks h = tr.hooks();
  h.initial_angular_velocity = {Eigen::Vector3d(0, w0, 0)};
  const auto r = run_compaction(sphere_between_punches(), steel, law_of(laws::kind_of<laws::Hertz>), o, h);
  REQUIRE(tr.v.size() == std::size_t(steps));
  const double m = steel.density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const double inertia = 0.4 * m * R * R;
  double w = w0;
  for (long k = 0; k < steps; ++k) {
    const double gap = R * std::exp(-double(k) * o.strain_per_step);  // the lever: centre to punch
    w -= 2 * o.punch_friction * hertz_wall_force(R - gap, steel) * gap / inertia *
         (tr.time[k + 1] - tr.time[k]);
  }
  REQUIRE(w > 0.2 * w0);
  REQUIRE(w < 0.8 * w0);
  // The friction forces of the two punches cancel: no translation; all kinetic energy is spin.
  CHECK(tr.v.back().norm() < 1e-9 * w0 * R);
  CHECK(r.curve.back().kinetic_energy == Approx(0.5 * inertia * w * w).epsilon(2e-4));
}

TEST_CASE("Initial angular velocities in a frictionless scene are refused", "[dem][friction]") {
  CompactionOptions o = punch_options(10);
  o.punch_friction = 0;
  RunHooks h;
  h.initial_angular_velocity = {Eigen::Vector3d(0, 1, 0)};
  CHECK_THROWS_WITH(run_compaction(sphere_between_punches(), steel, law_of(laws::kind_of<laws::Hertz>), o, h),
                    Catch::Contains("need friction"));
}

TEST_CASE("Energy bookkeeping closes with friction: boundary = kinetic + contact + damping",
          "[dem][friction][energy]") {
  // Stated tolerance: 1 % of the boundary work, as without friction (test_stability.cpp); the
  // friction work is part of the contact work (the tangential springs' work, trapezoid rule).
  for (bool periodic : {false, true}) {
    PackOptions po;
    po.count = periodic ? 64 : 32;
    po.radius = R;
    po.periodic = {periodic, periodic, periodic};
    if (periodic) po.density = 0.45;
    po.seed = 6;
    CompactionOptions o;
    o.rho_max = 0.8;
    o.strain_per_step = 1e-5;
    o.friction = o.wall_friction = o.punch_friction = 0.3;
    o.progress_seconds = 0;
    const auto k = periodic ? laws::kind_of<laws::Storakers> : laws::kind_of<laws::Harthong>;
    const auto r = run_compaction(random_packing(po), lead, law_of(k), o);
    REQUIRE(r.reached_target);
    const auto& m = r.curve.back();
    INFO((periodic ? "periodic: " : "walls: ") << "boundary " << m.wall_work << " contact "
                                                << m.contact_work << " (friction " << m.friction_work
                                                << ") damping " << m.damping_work << " kinetic "
                                                << m.kinetic_energy);
    REQUIRE(m.wall_work > 0);
    CHECK(m.friction_work > 0.005 * m.wall_work);  // friction did work
    CHECK(m.friction_work < m.contact_work);
    CHECK(m.kinetic_energy + m.contact_work + m.damping_work == Approx(m.wall_work).epsilon(0.01));
  }
}

TEST_CASE("In a single-action frictional die the punch force lost on the way down is the die "
          "walls' friction",
          "[dem][friction]") {
  const Packing packing = test::paper_packing(3);
  CompactionOptions o;
  o.loading = PathKind::die;
  o.single_action = true;
  o.rho_max = 0.8;
  o.strain_per_step = 2e-5;
  o.output_drho = 0.02;
  o.friction = 0.3;
  o.wall_friction = 0.3;
  o.progress_seconds = 0;
  const auto r = run_compaction(packing, lead, law_of(laws::kind_of<laws::Harthong>), o);
  REQUIRE(r.reached_target);
  const Eigen::Vector3d L0 = packing.hi - packing.lo;
  const double solid = packing.solid_volume();
  int checked = 0;
  for (const auto& m : r.curve) {
    if (m.density < 0.7) continue;
    const double Lz = solid / (m.density * L0.x() * L0.y());
    const double a_punch = L0.x() * L0.y();
    const std::array<double, 4> a_die{L0.y() * Lz, L0.y() * Lz, L0.x() * Lz, L0.x() * Lz};
    const double top = m.wall_stress[5] * a_punch, bottom = m.wall_stress[4] * a_punch;
    double drag = 0.0;  // z force of the particles on the die walls (down, < 0)
    for (int w = 0; w < 4; ++w) drag += m.wall_shear[w][2] * a_die[w];
    INFO("rho " << m.density << ": top " << top << " N, bottom " << bottom << " N, die walls " << drag << " N");
    CHECK(bottom < 0.97 * top);  // the die wall carries a share
    // Quasi-static balance; what is left is the packing's net acceleration (1.1 % of the top
    // force at most in this run, at rho 0.8).
    CHECK(top - bottom == Approx(-drag).margin(0.02 * top));
    ++checked;
  }
  CHECK(checked >= 3);
}

TEST_CASE("A frictional run resumes from its checkpoint to the same curve; other friction is refused",
          "[dem][friction][checkpoint]") {
  const Packing packing = test::paper_packing(2);
  CompactionOptions o;
  o.rho_max = 0.7;
  o.strain_per_step = 2e-5;
  o.output_drho = 0.02;
  o.friction = 0.3;
  o.wall_friction = 0.2;
  o.progress_seconds = 0;
  const auto law = law_of(laws::kind_of<laws::Harthong>);
  const auto whole = run_compaction(packing, lead, law, o);
  o.checkpoint = (std::filesystem::temp_directory_path() / "densa_test_friction_checkpoint.bin").string();
  std::filesystem::remove(o.checkpoint);
  o.max_steps = whole.steps / 2;
  REQUIRE_FALSE(run_compaction(packing, lead, law, o).reached_target);
  o.max_steps = 50000000;
  o.resume = true;
  const auto second = run_compaction(packing, lead, law, o);
  CHECK(second.resumed_from_step == whole.steps / 2);
  REQUIRE(second.reached_target);
  CHECK(second.steps == whole.steps);
  const auto &a = second.curve.back(), &b = whole.curve.back();
  CHECK(a.love_weber[2] == b.love_weber[2]);  // the same arithmetic: bit for bit
  CHECK(a.friction_work == b.friction_work);
  CHECK(a.kinetic_energy == b.kinetic_energy);
  o.friction = 0.31;
  CHECK_THROWS_WITH(run_compaction(packing, lead, law, o),
                    Catch::Contains("other inputs") && Catch::Contains("option.friction: checkpoint"));
  std::filesystem::remove(o.checkpoint);
}

TEST_CASE("A tall frictional die follows Janssen: bottom/top punch stress = exp(-4 mu_w K H / W)",
          "[dem][friction][janssen]") {
  // The scene of dem/engine/janssen.hpp (2000 spheres, W about 10.6 diameters), seed 1, K
  // measured in the run. Tolerance 10 %: over 5 seeds (bench/logs/janssen-2026-12-17.txt)
  // ratio / prediction - 1 has means of -4.0, -0.0, +3.6 % and standard deviations of 2.9,
  // 3.5, 2.2 % for mu_w = 0.1, 0.2, 0.3 (largest of the 15 runs 7.2 %): 10 % is about the mean
  // plus two standard deviations. In narrower dies (600 and 1200 spheres) the mu_w = 0.3 runs
  // lie 12-17 % above Janssen on average: the benchmark shows the trend with the width.
  const JanssenScene scene;
  for (double mu_w : {0.1, 0.2, 0.3}) {
    const JanssenRun j = janssen_run(scene, mu_w, 1);
    INFO("mu_w " << mu_w << ": K " << j.k << ", H/W " << j.aspect << ", bottom/top " << j.ratio
                 << ", Janssen " << j.predicted << ", mobilised mu " << j.mu_mobilised);
    CHECK(j.k > 0.3);  // a lateral stress, well below the axial one
    CHECK(j.k < 1.0);
    CHECK(j.ratio == Approx(j.predicted).epsilon(0.10));
    // Most of mu_w acts at the wall, and never more (Coulomb): 84-90 % in the benchmark.
    CHECK(j.mu_mobilised > 0.7 * mu_w);
    CHECK(j.mu_mobilised <= mu_w * (1 + 1e-12));
  }
}
