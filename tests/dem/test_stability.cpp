// Numerical stability: compaction to rho 0.99, and extreme inputs that either run correctly or
// stop with a diagnostic (never NaN in the output).
#include <catch2/catch.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "dem/engine/engine.hpp"
#include "dem/common/error.hpp"

using namespace densa;
using namespace densa::engine;

namespace {
Material material(double sigma0, double m) { return {"test", sigma0, m, 500 * sigma0, 0.3, 8000, "test"}; }

void check_finite(const CompactionResult& r) {
  for (const auto& m : r.curve) {
    for (double s : m.love_weber) REQUIRE(std::isfinite(s));
    for (double s : m.wall_stress) REQUIRE(std::isfinite(s));
    REQUIRE(std::isfinite(m.kinetic_energy));
  }
}

// The two diagnostics of dem/engine/engine.cpp, word for word: a contact whose overlap passed 1.5 R
// (or whose force is not finite), and a particle whose position is not finite.
const std::string kContactStop =
    R"(step (\d+): contact (\d+)-(\d+|wall[0-5])( \(image -?\d+,-?\d+,-?\d+\))? has overlap delta/R = )"
    R"((-?[0-9.]+) \(R the smaller radius\) and force (\S+) N )"
    R"(\(stiffness (\S+) N/m, dt (\S+) s\): the run is unstable; lower dt_safety or the strain per step)";
const std::string kParticleStop =
    R"(step (\d+): particle (\d+) has a non-finite position \(dt (\S+) s, stiffness (\S+) N/m\))";

// What the run showed the observer last: the step count and the positions (input order) from
// which the next force pass starts. A stop at step S comes before the observer's call for S + 1.
struct Watch {
  long step = 0;
  std::vector<Eigen::Vector3d> x;
  RunHooks hooks() {
    RunHooks h;
    h.observer = [this](long s, double, const std::vector<Eigen::Vector3d>& xs,
                        const std::vector<Eigen::Vector3d>&, int) {
      step = s;
      x = xs;
      return true;
    };
    return h;
  }
};

// Box of a run after `steps` steps at fixed strain (no servo): each loaded edge shrinks by
// exp(-strain) per step; walls close on the fixed centre (a periodic box keeps lo, but only
// its edges are used).
std::pair<Eigen::Vector3d, Eigen::Vector3d> box_after(const Packing& p, long steps, double strain,
                                                        std::array<bool, 3> loaded) {
  Eigen::Vector3d lo = p.lo, hi = p.hi;
  for (int a = 0; a < 3; ++a) {
    if (!loaded[a]) continue;
    const double c = 0.5 * (lo[a] + hi[a]), half = 0.5 * (hi[a] - lo[a]) * std::exp(-strain * double(steps));
    lo[a] = c - half;
    hi[a] = c + half;
  }
  return {lo, hi};
}

// Checks a stop against the engine's diagnostics: the exact wording, the step the run had
// reached, a particle or contact that exists, the trigger (overlap above 1.5 R_min / R_i or a
// non-finite force) and, when the contact's positions are known, the overlap it states.
// Returns which of the two it was ("contact", "particle").
std::string check_diagnostic(const std::string& msg, const Watch& w, const Packing& p,
                             const CompactionOptions& o) {
  INFO("diagnostic: " << msg);
  CHECK_THAT(msg, Catch::Matches(kContactStop) || Catch::Matches(kParticleStop));
  const int n = static_cast<int>(p.radii.size());
  const double r_min = *std::min_element(p.radii.begin(), p.radii.end());
  std::smatch m;
  if (std::regex_match(msg, m, std::regex(kContactStop))) {
    CHECK(std::stol(m[1]) == w.step);
    const int i = std::stoi(m[2]);
    REQUIRE(i >= 0);
    REQUIRE(i < n);
    const std::string other = m[3];
    // m[4]: the partner's periodic image, when not the particle itself
    const double overlap = std::stod(m[5]), force = std::stod(m[6]), k = std::stod(m[7]),
                 dt = std::stod(m[8]);
    CHECK((overlap > 1.5 * r_min / p.radii[i] - 1e-3 || !std::isfinite(force)));
    CHECK(k > 0);
    if (o.fixed_dt > 0) CHECK(dt == Approx(o.fixed_dt).epsilon(5e-3));  // printed to 3 digits
    // The overlap recomputed from the positions the force pass started from.
    const bool known = !w.x.empty() && !o.servo;
    const std::array<bool, 3> loaded = o.loading == PathKind::isostatic
                                           ? std::array<bool, 3>{true, true, true}
                                           : std::array<bool, 3>{false, false, true};
    const auto [lo, hi] = box_after(p, w.step, o.strain_per_step, loaded);
    double delta = std::nan("");
    if (other.rfind("wall", 0) == 0) {
      CHECK_FALSE(p.periodic[0]);
      const int wall = std::stoi(other.substr(4)), axis = wall / 2;
      if (known) {
        const double gap = wall % 2 == 0 ? w.x[i][axis] - lo[axis] : hi[axis] - w.x[i][axis];
        delta = 2 * (p.radii[i] - gap);  // mirror rule
      }
    } else {
      const int j = std::stoi(other);
      REQUIRE(j >= 0);
      REQUIRE(j < n);
      CHECK(j != i);
      if (known) {
        Eigen::Vector3d d = w.x[j] - w.x[i];
        for (int a = 0; a < 3; ++a)  // nearest image
          if (p.periodic[a]) d[a] -= (hi[a] - lo[a]) * std::round(d[a] / (hi[a] - lo[a]));
        delta = p.radii[i] + p.radii[j] - d.norm();
      }
    }
    if (std::isfinite(delta)) CHECK(overlap == Approx(delta / p.radii[i]).margin(1e-3));
    return "contact";
  }
  if (std::regex_match(msg, m, std::regex(kParticleStop))) {
    CHECK(std::stol(m[1]) == w.step);
    const int i = std::stoi(m[2]);
    CHECK(i >= 0);
    CHECK(i < n);
    if (o.fixed_dt > 0) CHECK(std::stod(m[3]) == Approx(o.fixed_dt).epsilon(5e-3));
    return "particle";
  }
  return "neither";
}

// Runs, and accepts either a finished compaction with finite, growing stress or a stop with
// one of the engine's diagnostics, checked by check_diagnostic.
void runs_or_stops_cleanly(const Packing& p, const Material& mat, double rho_max) {
  LawOptions law;
  CompactionOptions o;
  o.rho_max = rho_max;
  o.strain_per_step = 2e-5;
  o.output_drho = 0.02;
  o.progress_seconds = 0;
  Watch w;
  try {
    const auto r = run_compaction(p, mat, law, o, w.hooks());
    CHECK(r.reached_target);
    check_finite(r);
    const auto& last = r.curve.back();
    CHECK(last.love_weber[0] + last.love_weber[1] + last.love_weber[2] > 0);
  } catch (const SimulationError& e) {
    CHECK(check_diagnostic(e.what(), w, p, o) != "neither");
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

// The diagnostics themselves, forced: each case must stop, with its own message.
TEST_CASE("A time step far above the stable one stops naming the contact, step, overlap and dt",
          "[dem][stability]") {
  // Storakers between walls, and Harthong (with its tessellations) in a periodic box.
  const bool periodic = GENERATE(false, true);
  PackOptions po;
  po.count = 40;
  po.radius = 0.1e-3;
  po.density = 0.4;
  po.seed = 4;
  po.periodic = {periodic, periodic, periodic};
  const auto p = random_packing(po);
  LawOptions law;
  law.kind = periodic ? laws::kind_of<laws::Harthong> : laws::kind_of<laws::Storakers>;
  CompactionOptions o;
  o.rho_max = 0.9;
  o.strain_per_step = 2e-5;
  o.fixed_dt = 1e-5;  // about 60 x the stable step sqrt(m/k) of these spheres
  o.progress_seconds = 0;
  Watch w;
  std::string msg = "no stop";
  try {
    run_compaction(p, material(20.5e6, 4.17), law, o, w.hooks());
  } catch (const SimulationError& e) {
    msg = e.what();
  }
  INFO(msg);
  REQUIRE(msg != "no stop");
  REQUIRE(w.step > 0);  // it ran some steps first, so the step number is a real check
  CHECK(check_diagnostic(msg, w, p, o) == "contact");
}

TEST_CASE("A particle sent to infinity stops naming the particle, step and dt", "[dem][stability]") {
  PackOptions po;
  po.count = 40;
  po.radius = 0.1e-3;
  po.density = 0.4;
  po.seed = 4;
  const auto p = random_packing(po);
  LawOptions law;
  law.kind = laws::kind_of<laws::Storakers>;
  CompactionOptions o;
  o.rho_max = 0.9;
  o.fixed_dt = 1e-8;
  o.progress_seconds = 0;
  Watch w;
  RunHooks hooks = w.hooks();
  hooks.initial_velocity.assign(p.radii.size(), Eigen::Vector3d::Zero());
  hooks.initial_velocity[7] = {std::numeric_limits<double>::infinity(), 0.0, 0.0};
  std::string msg = "no stop";
  try {
    run_compaction(p, material(20.5e6, 4.17), law, o, hooks);
  } catch (const SimulationError& e) {
    msg = e.what();
  }
  // Its first move makes particle 7 (input order) non-finite, in step 0.
  CHECK_THAT(msg, Catch::StartsWith("step 0: particle 7 has a non-finite position (dt 1e-08 s,"));
  CHECK(check_diagnostic(msg, w, p, o) == "particle");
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
