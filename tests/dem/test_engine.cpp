// DEM engine: single-particle cells against the exact unit cell, a 2x2x2 lattice, the Hertz
// collision, quasi-static wall stress against Love-Weber, bad input.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <utility>

#include "dem/engine/engine.hpp"
#include "dem/common/error.hpp"
#include "support/dem_scenes.hpp"
#include "unitcell/unit_cell.hpp"

using namespace densa;
using namespace densa::engine;

namespace {
const double R = test::kPaperRadius;
const Material& lead = test::kLead;
using test::paper_packing;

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
std::vector<double> unit_cell_szz(const CompactionResult& r, laws::LawKind k, PathKind load) {
  const Eigen::Vector3d d = load == PathKind::isostatic ? Eigen::Vector3d(-1, -1, -1)
                                                       : Eigen::Vector3d(0, 0, -1);
  std::vector<double> densities;
  for (std::size_t i = 1; i < r.curve.size(); ++i) densities.push_back(r.curve[i].density);
  const auto path = unitcell::path_through_densities("dem", d, std::numbers::pi / 6, densities);
  unitcell::UnitCellOptions uo;
  uo.radius = R;
  const auto c = unitcell::compact<double>(uo, path, make_law_model(law_of(k), lead));
  std::vector<double> s{0.0};
  for (std::size_t i = 1; i < c.points.size(); ++i) s.push_back(c.points[i].stress[2]);
  return s;
}

// A random packing of spheres of radius 0.1 mm.
Packing random_spheres(int count, double density, unsigned seed, bool periodic) {
  PackOptions po;
  po.count = count;
  po.radius = 0.1e-3;
  po.density = density;
  po.periodic = {periodic, periodic, periodic};
  po.seed = seed;
  return random_packing(po);
}

CompactionOptions quick(PathKind load, double rho_max) {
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
    for (auto k : {laws::kind_of<laws::Storakers>, laws::kind_of<laws::Harthong>})
      for (PathKind load : {PathKind::isostatic, PathKind::die}) {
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

TEST_CASE("A 2x2x2 simple-cubic lattice gives the unit-cell curve", "[dem]") {
  for (bool periodic : {true, false}) {
    const auto r = run_compaction(lattice(2, periodic), lead, law_of(laws::kind_of<laws::Harthong>),
                                  quick(PathKind::isostatic, 0.9));
    const auto ref = unit_cell_szz(r, laws::kind_of<laws::Harthong>, PathKind::isostatic);
    for (std::size_t i = 2; i < r.curve.size(); ++i) {
      INFO((periodic ? "periodic" : "walls") << " rho " << r.curve[i].density);
      CHECK(r.curve[i].love_weber[2] == Approx(ref[i]).epsilon(5e-3));
    }
  }
}

TEST_CASE("Two Hertz spheres collide head-on: energy conserved, Hertz contact time", "[dem]") {
  // Centres 2.2 R apart in a big periodic box, approaching at v0 each; no damping.
  Packing p;
  p.centres = {{1e-3, 1e-3, 1e-3}, {1e-3 + 2.2 * R, 1e-3, 1e-3}};
  p.radii = {R, R};
  p.lo.setZero();
  p.hi = Eigen::Vector3d::Constant(4e-3);
  p.periodic = {true, true, true};
  const double v0 = 0.05;
  RunHooks hooks;
  hooks.initial_velocity = {{v0, 0, 0}, {-v0, 0, 0}};
  double t_in = -1, t_out = -1, ke_after = 0;
  hooks.observer = [&](long, double t, const auto&, const auto& v, int active) {
    if (active > 0 && t_in < 0) t_in = t;
    if (active == 0 && t_in >= 0 && t_out < 0) {
      t_out = t;
      ke_after = v[0].squaredNorm() + v[1].squaredNorm();
      return false;
    }
    return true;
  };
  CompactionOptions o;
  o.rho_max = 0.9;
  o.strain_per_step = 1e-15;  // no loading: a free collision
  o.local_damping = 0.0;
  o.dt_safety = 0.005;
  o.progress_seconds = 0;
  o.max_steps = 2000000;
  run_compaction(p, lead, law_of(laws::kind_of<laws::Hertz>), o, hooks);
  REQUIRE(t_out > t_in);
  CHECK(ke_after / (2 * v0 * v0) == Approx(1.0).epsilon(1e-4));
  // Hertz: t_c = 2.8683 (m*^2 / (R* E*^2 v_rel))^(1/5), m* = m/2, v_rel = 2 v0.
  const double m = lead.density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const double e_star = laws::effective_modulus(16e9, 0.44, 16e9, 0.44);
  const double tc = 2.8683 * std::pow((m / 2) * (m / 2) / ((R / 2) * e_star * e_star * 2 * v0), 0.2);
  CHECK(t_out - t_in == Approx(tc).epsilon(0.01));
}

TEST_CASE("Quasi-static compaction between walls: wall stresses equal Love-Weber", "[dem]") {
  // The paper's set-up: 32 lead spheres, R = 0.15 mm, 1 mm box, six walls.
  const auto packing = paper_packing(3);
  REQUIRE(packing.density() == Approx(0.452).margin(0.001));
  CompactionOptions o = quick(PathKind::isostatic, 0.8);
  o.strain_per_step = 2e-6;
  const auto r = run_compaction(packing, lead, law_of(laws::kind_of<laws::Storakers>), o);
  REQUIRE(r.reached_target);
  int checked = 0;
  for (const auto& m : r.curve) {
    const double p = (m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3;
    if (m.density < 0.6 || p < 1e5) continue;
    ++checked;
    INFO("rho " << m.density);
    for (int a = 0; a < 3; ++a) {
      const double wall = 0.5 * (m.wall_stress[2 * a] + m.wall_stress[2 * a + 1]);
      CHECK(wall == Approx(m.love_weber[a]).epsilon(0.02));
    }
    // Opposite walls carry the same stress (equilibrium of a quasi-static packing). The three
    // axes differ by the fabric of 32 random spheres under equal strain (the next test makes
    // them equal with the stress-controlled path).
    for (int a = 0; a < 3; ++a) CHECK(m.wall_stress[2 * a] == Approx(m.wall_stress[2 * a + 1]).epsilon(0.02));
    CHECK(m.inertial_number < 1e-3);
  }
  CHECK(checked >= 5);
}

TEST_CASE("Stress-controlled isostatic compaction: the six wall stresses agree", "[dem]") {
  // Same packing as above; the servo shares the strain among the axes so that their stresses
  // stay equal. Under equal strain the axes differ by the fabric (about 4 % here above rho
  // 0.65): the servo must do better than that by far, and bring all six within 2 %.
  const auto packing = paper_packing(3);
  double worst_of[2] = {0.0, 0.0};
  for (bool servo : {false, true}) {
    CompactionOptions o = quick(PathKind::isostatic, 0.8);
    o.strain_per_step = 2e-6;
    o.servo = servo;
    const auto r = run_compaction(packing, lead, law_of(laws::kind_of<laws::Storakers>), o);
    REQUIRE(r.reached_target);
    double worst = 0.0;
    int checked = 0;
    for (const auto& m : r.curve) {
      const double p = (m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3;
      if (m.density < 0.65 || p < 1e5) continue;
      ++checked;
      const double mean = (m.wall_stress[0] + m.wall_stress[1] + m.wall_stress[2] + m.wall_stress[3] +
                           m.wall_stress[4] + m.wall_stress[5]) / 6;
      for (int w = 0; w < 6; ++w) worst = std::max(worst, std::abs(m.wall_stress[w] / mean - 1));
      CHECK(m.inertial_number < 1e-3);
    }
    CHECK(checked >= 5);
    worst_of[servo] = worst;
  }
  INFO("largest wall deviation from the six-wall mean: strain control " << worst_of[0]
                                                                         << ", servo " << worst_of[1]);
  CHECK(worst_of[1] < 0.02);
  CHECK(worst_of[1] < 0.5 * worst_of[0]);
}

TEST_CASE("A time step above the critical one is caught with a diagnostic", "[dem]") {
  CompactionOptions o = quick(PathKind::isostatic, 0.9);
  o.fixed_dt = 1e-5;  // about ten times sqrt(m/k) of these contacts
  o.local_damping = 0.0;
  PackOptions po;
  po.seed = 5;
  CHECK_THROWS_WITH(run_compaction(random_packing(po), lead, law_of(laws::kind_of<laws::Hertz>), o),
                    Catch::Contains("unstable") || Catch::Contains("non-finite"));
}

TEST_CASE("Packings are validated", "[dem]") {
  Packing p = lattice(1, false);
  CHECK_NOTHROW(p.validate());
  p.radii[0] = -1;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("radius -1"));
  p = lattice(2, false);
  p.centres[1] = p.centres[0] + Eigen::Vector3d(R, 0, 0);
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("overlap"));
  p = lattice(1, false);
  p.centres[0].x() = 5 * R;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("not inside the box"));
  p.centres.clear();
  p.radii.clear();
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("empty"));
  CompactionOptions o;
  o.rho_max = 0.4;
  CHECK_THROWS_WITH(run_compaction(lattice(1, true), lead, law_of(laws::kind_of<laws::Hertz>), o),
                    Catch::Contains("must exceed"));
}

TEST_CASE("A run stopped by its step budget resumes from its checkpoint to the same curve", "[dem]") {
  const auto packing = paper_packing(2);
  CompactionOptions o = quick(PathKind::isostatic, 0.7);
  const auto whole = run_compaction(packing, lead, law_of(laws::kind_of<laws::Harthong>), o);
  o.checkpoint = (std::filesystem::temp_directory_path() / "densa_test_checkpoint.bin").string();
  std::filesystem::remove(o.checkpoint);
  o.max_steps = whole.steps / 2;
  const auto first = run_compaction(packing, lead, law_of(laws::kind_of<laws::Harthong>), o);
  REQUIRE_FALSE(first.reached_target);
  o.max_steps = 50000000;
  o.resume = true;
  const auto second = run_compaction(packing, lead, law_of(laws::kind_of<laws::Harthong>), o);
  CHECK(second.resumed_from_step == whole.steps / 2);
  REQUIRE(second.reached_target);
  CHECK(second.steps == whole.steps);
  CHECK(second.curve.back().density == whole.curve.back().density);
  CHECK(second.curve.back().love_weber[2] == Approx(whole.curve.back().love_weber[2]).epsilon(1e-12));
  // Other inputs are refused.
  o.rho_max = 0.72;
  CHECK_THROWS_WITH(run_compaction(packing, lead, law_of(laws::kind_of<laws::Harthong>), o),
                    Catch::Contains("other inputs"));
}

TEST_CASE("A compaction can stop at a target mean stress", "[dem]") {
  CompactionOptions o = quick(PathKind::isostatic, 0.95);
  o.stress_max = 5e6;
  const auto r = run_compaction(lattice(1, true), lead, law_of(laws::kind_of<laws::Storakers>), o);
  REQUIRE(r.reached_target);
  const auto& m = r.curve.back();
  const double p = (m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3;
  CHECK(p >= 5e6);
  CHECK(p < 5.2e6);  // one step past the target at most
  CHECK(m.density < 0.95);
}

TEST_CASE("Two and three threads give the one-thread result", "[dem]") {
  // A random periodic packing compacted for a few hundred steps: the runs differ only by the
  // order of floating-point sums, which a short run keeps small (a long run of a granular
  // packing amplifies it chaotically, so no long run is compared). 1200 spheres: every pass
  // (forces, integration, neighbour search, rebuild and step checks) splits at 512 per thread.
  // Three threads: a thread's force rows touched by two earlier ones, so that it integrates
  // some particles before and some after both earlier threads' force passes. Under the
  // isostatic servo the strain reads the step's stresses: the integration then runs in a
  // region of its own after the force pass.
  const auto p = random_spheres(1200, 0.55, 9, true);
  for (auto [mu, servo] : {std::pair{0.0, false}, std::pair{0.3, false}, std::pair{0.0, true}}) {
    INFO("friction " << mu << ", servo " << servo);  // with friction, the torques and springs too
    double lw[3][3], friction_work[3], kinetic[3];
    for (int threads : {1, 2, 3}) {
      CompactionOptions o = quick(PathKind::isostatic, 0.95);
      o.threads = threads;
      o.strain_per_step = 1e-4;
      o.max_steps = 600;
      o.friction = mu;
      o.servo = servo;
      const auto r = run_compaction(p, lead, law_of(laws::kind_of<laws::Hertz>), o);
      REQUIRE(r.curve.back().coordination > 2.0);
      REQUIRE(r.neighbour_builds > 1);
      for (int a = 0; a < 3; ++a) lw[threads - 1][a] = r.curve.back().love_weber[a];
      friction_work[threads - 1] = r.curve.back().friction_work;
      kinetic[threads - 1] = r.curve.back().kinetic_energy;
    }
    for (int t : {1, 2}) {
      INFO(t + 1 << " threads");
      for (int a = 0; a < 3; ++a) CHECK(lw[t][a] == Approx(lw[0][a]).epsilon(1e-8));
      CHECK(friction_work[t] == Approx(friction_work[0]).epsilon(1e-8));
      CHECK(kinetic[t] == Approx(kinetic[0]).epsilon(1e-6));
    }
    if (mu > 0) CHECK(friction_work[0] > 0);
  }
}

TEST_CASE("Two threads give the one-thread result in a die, with a law that keeps a state", "[dem]") {
  // Walls (contacts with j < 0 among the pairs) and Storakers's per-contact state: each thread's
  // rows must start from zero wherever the split of the list puts them, and the wall forces
  // and the state must be summed and carried alike. An intermediate version that left the
  // second thread's rows below its first uncleared ran away in exactly this scene.
  const auto p = random_spheres(1500, 0.42, 3, false);
  std::array<double, 6> wall[2];
  double lw[2][3];
  for (int threads : {1, 2}) {
    CompactionOptions o = quick(PathKind::die, 0.95);
    o.threads = threads;
    o.strain_per_step = 5e-5;
    o.max_steps = 1200;
    const auto r = run_compaction(p, lead, law_of(laws::kind_of<laws::Storakers>), o);
    REQUIRE(r.curve.back().coordination > 1.0);
    REQUIRE(r.neighbour_builds > 1);
    wall[threads - 1] = r.curve.back().wall_stress;
    for (int a = 0; a < 3; ++a) lw[threads - 1][a] = r.curve.back().love_weber[a];
  }
  CHECK(wall[0][5] > 0);
  for (int w = 0; w < 6; ++w) CHECK(wall[1][w] == Approx(wall[0][w]).epsilon(1e-8));
  for (int a = 0; a < 3; ++a) CHECK(lw[1][a] == Approx(lw[0][a]).epsilon(1e-8));
}

TEST_CASE("Skipping Voronoi refreshes below rho0 saves tessellations and keeps the curve", "[dem]") {
  // rho0 = 0.7: the law ignores rho until the cells pass it, so the refreshes asked for by the
  // volume change can go while the bound proves every cell below it. A 3x3x3 periodic lattice
  // moves affinely (u = 0), where the bound is tight; in random packings the non-affine motion
  // soon makes it vacuous (bench_skip measures how often it helps there).
  LawOptions law = law_of(laws::kind_of<laws::Harthong>);
  law.rho0 = 0.7;
  CompactionResult run[2];
  for (int skip : {0, 1}) {
    CompactionOptions o = quick(PathKind::isostatic, 0.85);
    o.voronoi_skip_below_rho0 = skip == 1;
    run[skip] = run_compaction(lattice(3, true), lead, law, o);
  }
  CHECK(run[0].refreshes_skipped == 0);
  CHECK(run[1].refreshes_skipped > 0);
  CHECK(run[1].tessellations < run[0].tessellations);
  REQUIRE(run[0].curve.size() == run[1].curve.size());
  for (std::size_t k = 0; k < run[0].curve.size(); ++k) {
    const auto& a = run[0].curve[k];
    const auto& b = run[1].curve[k];
    INFO("rho " << a.density);
    // The lattice's cells are cubes: rho is exact in both runs, so the curves agree closely.
    CHECK(b.love_weber[2] == Approx(a.love_weber[2]).epsilon(1e-6));
  }
}

TEST_CASE("A run's stage times are each stage's own and add up to its wall time at most", "[dem]") {
  // Harthong reads rho: the tessellations run inside the local-density stage, so that stage
  // holds at least their time; Storakers reads none, so its stage only checks a flag.
  for (auto k : {laws::kind_of<laws::Harthong>, laws::kind_of<laws::Storakers>}) {
    INFO("law " << laws::law_info(k).name);
    const auto r = run_compaction(paper_packing(1), lead, law_of(k), quick(PathKind::isostatic, 0.85));
    const StageSeconds& s = r.stages;
    for (double t : {s.neighbours, s.radii, s.local_density, s.forces, s.boundary, s.integration, s.output})
      CHECK(t >= 0.0);
    CHECK(s.sum() <= r.wall_seconds);
    CHECK(r.other_seconds() >= 0.0);
    CHECK(s.forces > 0.0);
    CHECK(s.neighbours > 0.0);
    if (k == laws::kind_of<laws::Harthong>) {
      REQUIRE(r.tessellations > 0);
      CHECK(s.local_density >= r.voronoi_seconds);
      CHECK(r.voronoi_seconds > 0.0);
    } else {
      CHECK(r.tessellations == 0);
      CHECK(s.local_density < s.forces);
    }
  }
}

TEST_CASE("The first-order cell update keeps rho closer to the cells than box scaling", "[dem]") {
  // Same packing and refresh policy; each tessellation measures how far the rho the law read
  // had drifted from the new cells (the truth at that step), in both runs.
  for (PathKind load : {PathKind::isostatic, PathKind::die}) {
    CompactionResult run[2];
    for (int predict : {0, 1}) {
      CompactionOptions o = quick(load, 0.9);
      o.voronoi_displacement = 0.1;
      o.voronoi_volume = 0.02;
      o.voronoi_predict = predict == 1;
      run[predict] = run_compaction(paper_packing(1), lead, law_of(laws::kind_of<laws::Harthong>), o);
    }
    INFO("path " << int(load) << " drift max " << run[0].rho_jump_max << " -> " << run[1].rho_jump_max
                 << ", rms " << run[0].rho_jump_rms << " -> " << run[1].rho_jump_rms);
    REQUIRE(run[0].tessellations > 5);
    CHECK(run[0].predictions == 0);
    CHECK(run[1].predictions > run[1].tessellations);
    CHECK(run[1].rho_jump_max < 0.5 * run[0].rho_jump_max);
    CHECK(run[1].rho_jump_rms < 0.5 * run[0].rho_jump_rms);
  }
}

TEST_CASE("One volume-conserving sphere in a periodic cell is the volume-conserving unit cell",
          "[dem][volume]") {
  // The same truncated-sphere kernel in both, but the DEM finds the free radius from the
  // contacts its neighbour list holds, one step behind, with its own time integration; the
  // unit cell from the lattice, exactly. Issue #12 asks for the three stresses within 1 %.
  LawOptions law = law_of(laws::kind_of<laws::Harthong>);
  law.volume_conserving = true;
  for (PathKind load : {PathKind::die, PathKind::isostatic}) {
    CompactionOptions o = quick(load, 0.88);
    o.strain_per_step = 1e-5;
    const auto r = run_compaction(lattice(1, true), lead, law, o);
    REQUIRE(r.reached_target);
    std::vector<double> densities;
    for (std::size_t i = 1; i < r.curve.size(); ++i) densities.push_back(r.curve[i].density);
    const auto path = unitcell::path_through_densities("dem", path_direction(load), std::numbers::pi / 6, densities);
    unitcell::UnitCellOptions uo;
    uo.radius = R;
    uo.volume_conserving = true;
    const auto uc = unitcell::compact<double>(uo, path, make_law_model(law, lead));
    for (std::size_t i = 1; i < r.curve.size(); ++i) {
      if (r.curve[i].density < 0.6) continue;
      INFO(path_name(load) << " rho " << r.curve[i].density);
      for (int a = 0; a < 3; ++a) CHECK(r.curve[i].love_weber[a] == Approx(uc.points[i].stress[a]).epsilon(1e-2));
    }
    // The lateral faces are loaded: rigid spheres give none in the die.
    if (load == PathKind::die) CHECK(r.curve.back().love_weber[0] > 0.3 * r.curve.back().love_weber[2]);
  }
}

TEST_CASE("Volume-conserving particles in a random die packing stay stable past rho 0.82",
          "[dem][volume]") {
  // Issue #12: the radii were solved each step at the neighbours' last radii, a Jacobi sweep of
  // the coupled radii whose alternating mode grows by ~ gain = beta sum A_k / A_free a step;
  // past gain ~ 1.5 (rho ~ 0.82 here) the radii oscillated from step to step until an overlap
  // passed 1.5 R (bench/logs/vc-dem-2026-12-16.txt; this run stopped at step 30038, rho 0.82).
  // The radius is now one Newton step a step with its own planes implicit. About 1 s.
  LawOptions law = law_of(laws::kind_of<laws::Harthong>);
  law.volume_conserving = true;
  CompactionOptions o = quick(PathKind::die, 0.9);
  std::string stop = "none";
  CompactionResult r;
  try {
    r = run_compaction(paper_packing(1), lead, law, o);
  } catch (const SimulationError& e) {
    stop = e.what();
  }
  INFO("stop: " << stop);
  REQUIRE(stop == "none");
  CHECK(r.reached_target);
  // The damping burns a small part of the boundary work (the contact work is not checked
  // against it: a growing radius raises every overlap of its particle without a force doing
  // work on it, so the contacts take more than the boundary gives).
  const auto& m = r.curve.back();
  INFO("damping / boundary work " << m.damping_work / m.wall_work);
  CHECK(m.damping_work < 0.05 * m.wall_work);
}

TEST_CASE("A law's contact state does not depend on the skin: a pair that leaves the list gets it back", "[dem]") {
  // Walls and one thread: the skin decides only which apart pairs the list holds and when it
  // is rebuilt, and neither moves a number (Hertz reads the same bits at any skin). A pair of
  // a law with a state (Storakers's and Harthong's largest overlap) that separates beyond
  // the skin and meets again must find its state, or it reloads as a new contact: with the
  // list forgetting them, these runs differed at skins 0.1 and 0.4 from rho 0.43 on.
  const auto p = random_spheres(300, 0.4, 3, false);
  auto die = [](double skin) {
    CompactionOptions o = quick(PathKind::die, 0.6);
    o.strain_per_step = 5e-5;
    o.skin = skin;
    return o;
  };
  for (auto kind : {laws::kind_of<laws::Storakers>, laws::kind_of<laws::Harthong>}) {
    INFO("law " << kind.index);
    std::vector<Measurement> curve[2];
    long returned[2] = {0, 0};
    for (int s = 0; s < 2; ++s) {
      const auto r = run_compaction(p, lead, law_of(kind), die(s == 0 ? 0.1 : 0.4));
      curve[s] = r.curve;
      returned[s] = r.states_returned;
    }
    CHECK(returned[0] > returned[1]);  // the small skin loses more pairs, and gets them back
    REQUIRE(curve[0].size() == curve[1].size());
    for (std::size_t k = 0; k < curve[0].size(); ++k) {
      INFO("point " << k << ", rho " << curve[0][k].density);
      for (int a = 0; a < 3; ++a) CHECK(curve[1][k].love_weber[a] == curve[0][k].love_weber[a]);
      CHECK(curve[1][k].contact_work == curve[0][k].contact_work);
      CHECK(curve[1][k].coordination == curve[0][k].coordination);
    }
    // The states of the pairs away from the list are part of the checkpoint: stopped half way
    // and resumed, the small skin's run ends where it ends uninterrupted.
    CompactionOptions o = die(0.1);
    o.checkpoint = (std::filesystem::temp_directory_path() / "densa_test_retired.bin").string();
    std::filesystem::remove(o.checkpoint);
    o.max_steps = curve[0].back().step / 2;
    REQUIRE_FALSE(run_compaction(p, lead, law_of(kind), o).reached_target);
    o.max_steps = 50000000;
    o.resume = true;
    const auto resumed = run_compaction(p, lead, law_of(kind), o);
    std::filesystem::remove(o.checkpoint);
    REQUIRE(resumed.reached_target);
    CHECK(resumed.states_returned == returned[0]);
    for (int a = 0; a < 3; ++a) CHECK(resumed.curve.back().love_weber[a] == curve[0].back().love_weber[a]);
  }
}
