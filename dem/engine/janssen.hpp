#pragma once
// The Janssen / Shaxby-Evans check of die-wall friction, one scene for the test and the
// benchmark (tests/dem/test_friction.cpp, bench/bench_janssen.cpp): a tall single-action die,
// compacted to a density, then the bottom/top punch stress ratio against
//     sigma_bottom / sigma_top = exp(-4 mu_w K H / W)
// (a square die of side W: the wall's friction mu_w K sigma_z on the perimeter 4 W of a slice
// of area W^2), with K the lateral/axial stress ratio measured in the same run: the mean
// die-wall stress over the mean axial stress (Love-Weber szz), which is K for a constant K.
// Janssen takes the wall friction as fully mobilised (tau = mu_w sigma_n everywhere); the run
// also measures how much of it is, mu_m = mean |tau_z| / mean sigma_n, and predicts with it.
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <string>

#include "dem/engine/engine.hpp"

namespace densa::engine {

struct JanssenScene {
  int count = 2000;              // spheres: W is about 10.6 diameters (in narrower dies the
                                 // wall layer's order shows: bench/README.md, "Janssen")
  double width = 1e-3;           // W [m]
  double aspect = 2.5;           // initial height / W
  double loose_density = 0.35;   // of the packing
  double rho_max = 0.62;         // end of the compression (jammed, quasi-static)
  double friction = 0.3;         // between particles
  double strain_per_step = 5e-5;
  Material material{"copper", 500e6, 3.33, 120e9, 0.34, 8960, "Janssen scene"};

  std::string describe() const {
    return fmt::format("Janssen die: {} spheres in W x W x {} W (W {} mm, loose density {}), single "
                       "action to rho {}, Hertz {} (E {} GPa), particle friction {}, strain {} a step",
                       count, aspect, width * 1e3, loose_density, rho_max, material.name,
                       material.young * 1e-9, friction, strain_per_step);
  }
};

struct JanssenRun {
  double k = 0.0, aspect = 0.0;   // K and H / W at the end
  double ratio = 0.0;             // bottom / top punch stress
  double mu_mobilised = 0.0;      // die walls' mean |tau_z| / mean sigma_n
  double predicted = 0.0;         // exp(-4 mu_w K H / W)
  double predicted_mobilised = 0.0;  // exp(-4 mu_m K H / W)
  double top_stress = 0.0, seconds = 0.0;
};

inline JanssenRun janssen_run(const JanssenScene& s, double mu_w, unsigned seed) {
  PackOptions po;
  po.count = s.count;
  po.box = {s.width, s.width, s.aspect * s.width};
  po.radius = std::cbrt(s.loose_density * po.box.prod() / (s.count * 4.0 / 3.0 * std::numbers::pi));
  po.seed = seed;
  const Packing packing = random_packing(po);
  CompactionOptions o;
  o.loading = PathKind::die;
  o.single_action = true;
  o.rho_max = s.rho_max;
  o.strain_per_step = s.strain_per_step;
  o.friction = s.friction;
  o.wall_friction = mu_w;
  o.output_drho = 0.05;
  o.progress_seconds = 0;
  LawOptions law;
  law.kind = laws::kind_of<laws::Hertz>;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_compaction(packing, s.material, law, o);
  JanssenRun j;
  j.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Measurement& m = r.curve.back();
  const double die = 0.25 * (m.wall_stress[0] + m.wall_stress[1] + m.wall_stress[2] + m.wall_stress[3]);
  j.k = die / m.love_weber[2];
  const double height = packing.solid_volume() / (m.density * s.width * s.width);
  j.aspect = height / s.width;
  j.top_stress = m.wall_stress[5];
  j.ratio = m.wall_stress[4] / m.wall_stress[5];
  j.predicted = std::exp(-4.0 * mu_w * j.k * j.aspect);
  double shear = 0.0;
  for (int w = 0; w < 4; ++w) shear += 0.25 * std::abs(m.wall_shear[w][2]);
  j.mu_mobilised = shear / die;
  j.predicted_mobilised = std::exp(-4.0 * j.mu_mobilised * j.k * j.aspect);
  return j;
}

}  // namespace densa::engine
