// Compaction to full density with default settings (issue #12): copper in a closed die used to
// stop between rho 0.96 and 0.99 with an overlap above 1.5 R. The cause (bench/logs/
// dense-2026-12-16.txt): the Harthong law's elastic unloading stiffness k_u = 2 E* a_max
// (Sneddon) fell below its loading tangent 2 sigma0 R S dh/ddelta once S grows like
// 1/(1 - rho), so a contact that loads a little and unloads again returned more work than it
// absorbed; the contacts fed the kinetic energy until an overlap passed 1.5 R. The time step was
// not the cause: a critical stiffness that covers the loading tangent on the elastic branch
// still stopped (the log). The fix floors k_u by the largest loading secant of the contact's
// history (dem/laws/harthong.hpp); both tests below check it.
#include <catch2/catch.hpp>
#include <string>
#include <variant>

#include "dem/common/error.hpp"
#include "dem/common/law_model.hpp"
#include "dem/engine/engine.hpp"

using namespace densa;
using namespace densa::engine;

namespace {
// datasets/materials.toml [copper].
Material copper() { return {"copper", 500.0e6, 3.33, 120.0e9, 0.34, 8960.0, "materials.toml"}; }
}  // namespace

TEST_CASE("A Harthong contact at rho 0.99 does not return more work than a small load-unload "
          "cycle gave it",
          "[dem][dense]") {
  // Dissipation: load from overlap d0 to d0 + e, come back to d0. The force at d0 after the
  // excursion must not exceed the force there on the way in, else the cycle's work
  // 0.5 e (F(d0) before - F(d0) after) (trapezoid, exact for the linear branches) is negative.
  const auto model = make_law_model(LawOptions{}, copper());
  const auto& p = std::get<laws::HarthongParams<double>>(model);
  const double radius = 0.15e-3;
  const laws::ContactGeometry<double> in{0.4 * radius, 0.5 * radius};  // h/R = 0.2, a pair
  const laws::ContactGeometry<double> out{0.4 * radius + 1e-4 * radius, 0.5 * radius};
  for (double rho : {0.9, 0.99}) {
    laws::Harthong::State<double> s{};
    // Reach d0 in small loading steps, as a compaction does.
    laws::LawOutput<double> at_d0{};
    for (int k = 1; k <= 1000; ++k)
      at_d0 = laws::Harthong::evaluate({in.delta * k / 1000.0, in.r_star}, rho, p, s);
    laws::Harthong::evaluate(out, rho, p, s);
    const auto back = laws::Harthong::evaluate(in, rho, p, s);
    INFO("rho " << rho << ": force at d0 loading " << at_d0.force << " N, after the excursion "
                << back.force << " N");
    CHECK(back.force <= at_d0.force * (1 + 1e-12));
  }
}

TEST_CASE("Copper in a closed die reaches rho 0.99 with default settings", "[dem][dense]") {
  // Seeds 1 and 3 of the paper's set-up (32 spheres, R = 0.15 mm, 1 mm box, six walls): both
  // stopped before the fix, and both still stop with a critical stiffness that covers the
  // loading tangent on the elastic branch (the log), so the test tells that fix from one of the
  // cause. About 2 s each.
  const unsigned seed = GENERATE(1u, 3u);
  PackOptions po;
  po.seed = seed;
  const Packing p = random_packing(po);
  CompactionOptions o;
  o.loading = PathKind::die;
  o.rho_max = 0.99;
  o.progress_seconds = 0;
  std::string stop = "none";
  CompactionResult r;
  try {
    r = run_compaction(p, copper(), LawOptions{}, o);
  } catch (const SimulationError& e) {
    stop = e.what();
  }
  INFO("seed " << seed << ": stop " << stop);
  REQUIRE(stop == "none");
  CHECK(r.reached_target);
  // No energy from nowhere: the contacts absorbed work (stored or plastic) overall, and the
  // bookkeeping closes as in test_stability.cpp.
  const auto& m = r.curve.back();
  CHECK(m.contact_work > 0);
  CHECK(m.kinetic_energy + m.contact_work + m.damping_work == Approx(m.wall_work).epsilon(0.01));
  // Quasi-static: the damping burns a small part of the boundary work. Energy returned by the
  // contacts shows up here first (the log: 0.6-56 times the boundary work in runs that survived
  // it with a smaller step, 0.0004-0.015 with a non-generative unloading).
  CHECK(m.damping_work < 0.1 * m.wall_work);
}
