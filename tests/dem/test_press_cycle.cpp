// The press cycle: compress, unload the punch, release the die walls; the phases in order,
// the walls let go, spring-back positive and bounded, the energy closing over the whole cycle;
// a frictional cycle to rho 0.95 stays stable; bad combinations are refused.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "dem/engine/engine.hpp"
#include "dem/common/error.hpp"
#include "support/dem_scenes.hpp"

using namespace densa;
using namespace densa::engine;

namespace {
const double R = test::kPaperRadius;
const Material& lead = test::kLead;
const Material& copper = test::kCopper;
using test::paper_packing;

CompactionOptions cycle_options(double rho_max, double mu, double strain) {
  CompactionOptions o;
  o.loading = PathKind::die;
  o.single_action = true;
  o.cycle = true;
  o.rho_max = rho_max;
  o.strain_per_step = strain;
  o.friction = o.wall_friction = o.punch_friction = mu;
  o.progress_seconds = 0;
  return o;
}

LawOptions harthong() {
  LawOptions law;
  law.kind = laws::kind_of<laws::Harthong>;
  return law;
}
}  // namespace

TEST_CASE("A press cycle of lead and copper: phases in order, the walls let go, spring-back "
          "positive and bounded, energy closed",
          "[dem][cycle]") {
  for (const Material* mat : {&lead, &copper}) {
    const CompactionOptions o = cycle_options(0.9, 0.3, 1e-5);
    const auto r = run_compaction(paper_packing(4), *mat, harthong(), o);
    INFO(mat->name);
    REQUIRE(r.reached_target);
    const auto& c = r.cycle;
    REQUIRE(c.done);
    // The phases come in order; the compression, the unloading and the end are all there.
    for (std::size_t k = 1; k < r.curve.size(); ++k) REQUIRE(r.curve[k].phase >= r.curve[k - 1].phase);
    for (Phase ph : {Phase::compress, Phase::unload, Phase::done})
      CHECK(std::any_of(r.curve.begin(), r.curve.end(), [&](const Measurement& m) { return m.phase == int(ph); }));
    // The punch let go: its last unloading point carries at most release_fraction of the peak.
    const auto last_unload = std::find_if(r.curve.rbegin(), r.curve.rend(),
                                          [](const Measurement& m) { return m.phase == int(Phase::unload); });
    REQUIRE(last_unload != r.curve.rend());
    CHECK(std::max(last_unload->wall_stress[4], last_unload->wall_stress[5]) <=
          o.release_fraction * c.peak_punch_stress * (1 + 1e-9));
    // After the release no wall holds the compact.
    const auto& end = r.curve.back();
    for (int w = 0; w < 6; ++w) CHECK(end.wall_stress[w] <= 1e-3 * c.peak_punch_stress);
    INFO("peak " << c.peak_density << " unloaded " << c.unloaded_density << " final " << c.final_density
                 << " spring-back axial " << c.springback_axial << " radial " << c.springback_radial
                 << " residual die stress " << c.residual_die_stress);
    CHECK(c.peak_density == Approx(0.9).margin(1e-4));
    CHECK(c.peak_bottom_ratio < 1.0);  // friction on the die wall: the bottom punch sees less
    CHECK(c.springback_axial > 0.0);   // the compact grows back
    CHECK(c.springback_axial < 0.1);
    CHECK(c.springback_radial >= 0.0);
    CHECK(c.springback_radial < 0.01);
    CHECK(c.unloaded_density < c.peak_density);
    CHECK(c.final_density <= c.unloaded_density);
    CHECK(c.residual_die_stress >= 0.0);
    CHECK(c.residual_die_stress < c.peak_die_stress);
    // Boundary work = kinetic + contact + damping over the whole cycle (unloading included).
    CHECK(end.kinetic_energy + end.contact_work + end.damping_work == Approx(end.wall_work).epsilon(0.01));
  }
}

TEST_CASE("A press cycle to rho 0.95 with mu = 0.5 everywhere ends without an overlap blowing up",
          "[dem][cycle][stability]") {
  for (const Material* mat : {&lead, &copper})
    for (unsigned seed : {2u, 4u}) {
      INFO(mat->name << " seed " << seed);
      const auto r = run_compaction(paper_packing(seed), *mat, harthong(), cycle_options(0.95, 0.5, 2e-5));
      REQUIRE(r.reached_target);
      CHECK(r.cycle.done);
      for (const auto& m : r.curve) REQUIRE(std::isfinite(m.kinetic_energy));
      // Bounded: the law's elastic unloading (2 E* a_max, or the loading secant) is soft in a
      // dense packing, so copper at rho 0.95 springs back by several per cent (one seed 13 %
      // when measured), far above a real compact's few tenths: the bound says no blow-up.
      CHECK(r.cycle.springback_axial > 0.0);
      CHECK(r.cycle.springback_axial < 0.25);
      CHECK(std::abs(r.cycle.springback_radial) < 0.05);
    }
}

TEST_CASE("A press cycle needs a die between walls", "[dem][cycle]") {
  CompactionOptions o = cycle_options(0.9, 0.0, 1e-5);
  o.loading = PathKind::isostatic;
  o.single_action = false;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("cycle") && Catch::Contains("die path"));
  PackOptions po;
  po.count = 32;
  po.radius = R;
  po.periodic = {true, true, true};
  po.density = 0.45;
  CHECK_THROWS_WITH(run_compaction(random_packing(po), lead, harthong(), cycle_options(0.9, 0.0, 1e-5)),
                    Catch::Contains("between walls") && Catch::Contains("periodic"));
  o = cycle_options(0.9, 0.0, 1e-5);
  o.release_fraction = 0.7;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("release_fraction = 0.7") && Catch::Contains("(0, 0.5)"));
}

TEST_CASE("A press cycle stopped while unloading resumes from its checkpoint to the same end",
          "[dem][cycle][checkpoint]") {
  CompactionOptions o = cycle_options(0.8, 0.3, 2e-5);
  const auto whole = run_compaction(paper_packing(4), lead, harthong(), o);
  REQUIRE(whole.cycle.done);
  // The first step of the unloading, from the curve: stop a little after it.
  long unload_step = -1;
  for (const auto& m : whole.curve)
    if (m.phase == int(Phase::unload)) {
      unload_step = m.step;
      break;
    }
  REQUIRE(unload_step > 0);
  o.checkpoint = (std::filesystem::temp_directory_path() / "densa_test_cycle_checkpoint.bin").string();
  std::filesystem::remove(o.checkpoint);
  o.max_steps = unload_step + 10;
  const auto first = run_compaction(paper_packing(4), lead, harthong(), o);
  REQUIRE_FALSE(first.reached_target);
  CHECK(first.curve.back().phase == int(Phase::unload));
  o.max_steps = 50000000;
  o.resume = true;
  const auto second = run_compaction(paper_packing(4), lead, harthong(), o);
  REQUIRE(second.cycle.done);
  CHECK(second.steps == whole.steps);
  CHECK(second.cycle.springback_axial == whole.cycle.springback_axial);  // bit for bit
  CHECK(second.cycle.residual_die_stress == whole.cycle.residual_die_stress);
  CHECK(second.cycle.peak_punch_stress == whole.cycle.peak_punch_stress);
  o.hold_steps = 5;  // another cycle: refused
  CHECK_THROWS_WITH(run_compaction(paper_packing(4), lead, harthong(), o),
                    Catch::Contains("option.hold_steps: checkpoint"));
  std::filesystem::remove(o.checkpoint);
}
