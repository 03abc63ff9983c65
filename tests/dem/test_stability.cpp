// Numerical stability: compaction to rho 0.99, and extreme inputs that either run correctly or
// stop with a diagnostic (never NaN in the output).
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/engine.hpp"
#include "dem/error.hpp"

using namespace densa;
using namespace densa::dem;

namespace {
Material material(double sigma0, double m) { return {"test", sigma0, m, 500 * sigma0, 0.3, 8000, "test"}; }

void check_finite(const CompactionResult& r) {
  for (const auto& m : r.curve) {
    for (double s : m.love_weber) REQUIRE(std::isfinite(s));
    for (double s : m.wall_stress) REQUIRE(std::isfinite(s));
    REQUIRE(std::isfinite(m.kinetic_energy));
  }
}

// Runs, and accepts either a finished compaction with finite, growing stress or a stop with a
// diagnostic naming the step.
void runs_or_stops_cleanly(const Packing& p, const Material& mat, double rho_max) {
  LawOptions law;
  CompactionOptions o;
  o.rho_max = rho_max;
  o.strain_per_step = 2e-5;
  o.output_drho = 0.02;
  o.progress_seconds = 0;
  try {
    const auto r = run_compaction(p, mat, law, o);
    CHECK(r.reached_target);
    check_finite(r);
    const auto& last = r.curve.back();
    CHECK(last.love_weber[0] + last.love_weber[1] + last.love_weber[2] > 0);
  } catch (const SimulationError& e) {
    CHECK_THAT(e.what(), Catch::Contains("step"));
  }
}
}  // namespace

TEST_CASE("Harthong compaction of a random packing to rho 0.99 does not blow up", "[dem][stability]") {
  PackOptions po;
  po.seed = 11;
  const auto p = random_packing(po);
  LawOptions law;
  CompactionOptions o;
  o.rho_max = 0.99;
  o.strain_per_step = 2e-5;
  o.progress_seconds = 0;
  const auto r = run_compaction(p, material(20.5e6, 4.17), law, o);
  REQUIRE(r.reached_target);
  check_finite(r);
  // Stress keeps rising to the end, and the time step shrank with the stiffness.
  CHECK(r.curve.back().love_weber[2] > r.curve[r.curve.size() / 2].love_weber[2]);
  CHECK(r.curve.back().dt < r.curve[1].dt);
}

TEST_CASE("Extreme inputs run correctly or stop with a diagnostic", "[dem][stability]") {
  PackOptions po;
  po.count = 40;
  po.radius = 0.1e-3;
  po.density = 0.4;
  po.seed = 4;
  SECTION("polydispersity 1:5") {
    po.polydispersity = 2.0 / 3.0;
    runs_or_stops_cleanly(random_packing(po), material(20.5e6, 4.17), 0.9);
  }
  SECTION("m from 1.5 to 20") {
    for (double m : {1.5, 20.0}) runs_or_stops_cleanly(random_packing(po), material(20.5e6, m), 0.9);
  }
  SECTION("sigma0 from 1 MPa to 1 GPa") {
    for (double s0 : {1e6, 1e9}) runs_or_stops_cleanly(random_packing(po), material(s0, 4.17), 0.9);
  }
  SECTION("very loose and dense starts") {
    po.density = 0.15;
    runs_or_stops_cleanly(random_packing(po), material(20.5e6, 4.17), 0.9);
    po.density = 0.55;  // periodic: walls cap a random packing of 40 spheres lower
    po.periodic = {true, true, true};
    runs_or_stops_cleanly(random_packing(po), material(20.5e6, 4.17), 0.9);
  }
}

TEST_CASE("Energy bookkeeping closes: boundary work = kinetic + contact work + damping", "[dem][energy]") {
  // Stated tolerance: 1 % of the boundary work (the boundary and contact work are each
  // integrated with first- or second-order rules over about 1e5 steps).
  for (bool periodic : {false, true})
    for (auto k : {laws::kind_of<laws::Storakers>, laws::kind_of<laws::Harthong>}) {
      PackOptions po;
      po.count = periodic ? 64 : 32;
      po.radius = 0.15e-3;
      po.periodic = {periodic, periodic, periodic};
      if (periodic) po.density = 0.45;
      po.seed = 6;
      LawOptions law;
      law.kind = k;
      CompactionOptions o;
      o.rho_max = 0.85;
      o.strain_per_step = 1e-5;
      o.progress_seconds = 0;
      const auto r = run_compaction(random_packing(po), material(20.5e6, 4.17), law, o);
      const auto& m = r.curve.back();
      INFO((periodic ? "periodic " : "walls ") << laws::law_info(k).name << ": boundary " << m.wall_work
                                              << " contact " << m.contact_work << " damping "
                                              << m.damping_work << " kinetic " << m.kinetic_energy);
      REQUIRE(m.wall_work > 0);
      CHECK(m.kinetic_energy + m.contact_work + m.damping_work == Approx(m.wall_work).epsilon(0.01));
    }
}
