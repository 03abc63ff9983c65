// Benchmark: what skipping unneeded work saves, and what it costs in accuracy.
//
// 1. Skipping (32 lead spheres, six walls, isostatic to 0.95; 2000 periodic spheres to 0.8):
//    no tessellation for a law that does not read rho, tessellation only on non-affine motion
//    or volume change (against every 100 steps), none while every cell is certainly below
//    rho0 (rho0 0.52 and 0.7, with and without), and neighbour lists rebuilt on displacement
//    (against a near-zero skin that rebuilds about every step). Frictionless scenes carry no
//    rotation or tangential state at all (nothing to time).
// 2. Refresh policy, error against cost: at every tessellation the engine measures how far the
//    rho the law read had drifted from the new cells (max and rms over particles and
//    refreshes); thresholds with and without the first-order cell update, against a
//    tessellation every 20 steps (the final stress's deviation from that run is also shown;
//    random packings are chaotic, so it mixes the policy's error with scatter).
// 3. The paper's second scene (4000 copper spheres, periodic, to 0.95) at the default policy on
//    one and two threads: the tessellation's share of a real run.
// Writes bench/logs/skip-DATE.txt (about 9 minutes). Usage: bench_skip [log folder]
#include <fmt/format.h>

#include "bench/bench_log.hpp"
#include "dem/engine/engine.hpp"

using namespace densa;

namespace {
const Material lead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "bench"};

Packing scene(int n) {
  engine::PackOptions po;
  po.count = n;
  if (n > 32) {
    po.radius = 0.1e-3;
    po.density = 0.45;
    po.periodic = {true, true, true};
  }
  return engine::random_packing(po);
}

double mean_stress(const engine::CompactionResult& r) {
  const auto& m = r.curve.back();
  return (m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3.0;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "bench/logs";
  bench::BenchLog log("bench_skip", "lead, six walls (32) or periodic (2000), seed 1, one thread");
  log.out("## 1. Skipped work (isostatic; 2000 spheres at 1e-5 strain per step)\n");
  log.out(fmt::format("{:<6} {:<34} {:>9} {:>9} {:>8} {:>8} {:>9} {:>7} {:>9} {:>10}\n", "N",
                      "setting", "seconds", "steps", "builds", "tess", "tess_s", "tess_%",
                      "skipped", "p_end_MPa"));
  for (int n : {32, 2000}) {
    const auto p = scene(n);
    struct Case {
      std::string name;
      laws::LawKind law;
      int every;
      double skin;
      double rho0 = laws::kDefaultRho0;
      bool skip_below_rho0 = true;
    };
    const auto H = laws::kind_of<laws::Harthong>;
    for (const Case& c : {Case{"storakers (no tessellation)", laws::kind_of<laws::Storakers>, 0, 0.2},
                          Case{"harthong default policy", H, 0, 0.2},
                          Case{"harthong no rho0 skip", H, 0, 0.2, laws::kDefaultRho0, false},
                          Case{"harthong rho0 0.7", H, 0, 0.2, 0.7},
                          Case{"harthong rho0 0.7 no rho0 skip", H, 0, 0.2, 0.7, false},
                          Case{"harthong tessellation every 100", H, 100, 0.2},
                          Case{"harthong skin 0.001 R", H, 0, 0.001}}) {
      engine::CompactionOptions o;
      o.rho_max = n > 32 ? 0.8 : 0.95;
      o.strain_per_step = n > 32 ? 1e-5 : 2e-6;
      o.voronoi_every = c.every;
      o.skin = c.skin;
      o.voronoi_skip_below_rho0 = c.skip_below_rho0;
      o.progress_seconds = 0;
      LawOptions law;
      law.kind = c.law;
      law.rho0 = c.rho0;
      const auto r = engine::run_compaction(p, lead, law, o);
      log.out(fmt::format("{:<6} {:<34} {:>9.2f} {:>9} {:>8} {:>8} {:>9.2f} {:>7.1f} {:>9} {:>10.3f}\n",
                          n, c.name, r.wall_seconds, r.steps, r.neighbour_builds, r.tessellations,
                          r.voronoi_seconds, 100 * r.voronoi_seconds / r.wall_seconds,
                          r.refreshes_skipped, mean_stress(r) / 1e6));
    }
  }
  log.out("# skipped: steps on which the refresh policy asked for a tessellation that the rho0 "
          "bound made unnecessary (every cell certainly below rho0)\n\n");

  log.out("## 2. Refresh policy: drift of the rho the law read, at each refresh, against cost\n");
  log.out(fmt::format("{:<24} {:<30} {:>8} {:>7} {:>8} {:>7} {:>8} {:>10} {:>10} {:>10} {:>8}\n",
                      "scene", "policy", "seconds", "tess", "tess_s", "tess_%", "updates",
                      "drift_max", "drift_rms", "p_end_MPa", "dev_%"));
  struct Scene {
    std::string name;
    int n;
    PathKind load;
    double rho_max, strain_per_step;
    bool all_policies;
  };
  struct Policy {
    std::string name;
    bool predict;
    double displacement, volume;
    int every = 0;
  };
  const std::vector<Policy> policies{
      {"every 20 steps (reference)", true, 0.3, 0.05, 20},
      {"box scaling, 0.1 R / 2 %", false, 0.1, 0.02},
      {"first order, 0.1 R / 2 %", true, 0.1, 0.02},
      {"first order, 0.3 R / 5 % *", true, 0.3, 0.05},
      {"first order, 0.5 R / 5 %", true, 0.5, 0.05},
      {"first order, 0.3 R / 10 %", true, 0.3, 0.10},
      {"box scaling, 0.3 R / 5 %", false, 0.3, 0.05}};
  const auto iso = PathKind::isostatic, die = PathKind::die;
  for (const Scene& sc : {Scene{"32 walls isostatic", 32, iso, 0.95, 2e-6, true},
                          Scene{"32 walls die", 32, die, 0.95, 2e-6, true},
                          Scene{"2000 periodic iso 1e-5", 2000, iso, 0.8, 1e-5, true},
                          Scene{"2000 periodic iso 2e-6", 2000, iso, 0.8, 2e-6, false}}) {
    const auto p = scene(sc.n);
    double p_ref = 0.0;
    for (const Policy& pol : policies) {
      // The slow scene at the default rate: the default and the old default only.
      if (!sc.all_policies && pol.name.back() != '*' && pol.name.rfind("box scaling, 0.1", 0) != 0)
        continue;
      engine::CompactionOptions o;
      o.loading = sc.load;
      o.rho_max = sc.rho_max;
      o.strain_per_step = sc.strain_per_step;
      o.voronoi_predict = pol.predict;
      o.voronoi_displacement = pol.displacement;
      o.voronoi_volume = pol.volume;
      o.voronoi_every = pol.every;
      o.progress_seconds = 0;
      LawOptions law;
      law.kind = laws::kind_of<laws::Harthong>;
      const auto r = engine::run_compaction(p, lead, law, o);
      const double pe = mean_stress(r);
      if (pol.every > 0) p_ref = pe;
      log.out(fmt::format("{:<24} {:<30} {:>8.2f} {:>7} {:>8.2f} {:>7.1f} {:>8} {:>10.2e} {:>10.2e} {:>10.3f} {:>8}\n",
                          sc.name, pol.name, r.wall_seconds, r.tessellations, r.voronoi_seconds,
                          100 * r.voronoi_seconds / r.wall_seconds, r.predictions, r.rho_jump_max,
                          r.rho_jump_rms, pe / 1e6,
                          p_ref > 0 ? fmt::format("{:.2f}", 100 * (pe / p_ref - 1)) : "-"));
    }
  }
  log.out("# drift: |rho the law read - rho of the new tessellation| at each refresh, max and rms "
          "over particles and refreshes; updates: first-order cell updates between refreshes; "
          "dev: final mean stress against the every-20-steps run; * the default\n");

  // 3. The paper's second scene at the default policy: the tessellation's share on one and two
  //    threads (its cells are split over threads, its triangulation is not).
  log.out("\n## 3. 4000 copper spheres, periodic, isostatic to 0.95 (the paper's second scene), default policy\n");
  log.out(fmt::format("{:>7} {:>9} {:>9} {:>7} {:>8} {:>7} {:>10} {:>10}\n", "threads", "seconds",
                      "steps", "tess", "tess_s", "tess_%", "drift_max", "drift_rms"));
  const Material copper{"copper", 500e6, 3.33, 120e9, 0.34, 8960, "bench"};
  engine::PackOptions pc;
  pc.count = 4000;
  pc.radius = 0.1e-3;
  pc.density = 0.5;
  pc.periodic = {true, true, true};
  const auto p4000 = engine::random_packing(pc);
  for (int threads : {1, 2}) {
    engine::CompactionOptions o;
    o.rho_max = 0.95;
    o.threads = threads;
    o.progress_seconds = 0;
    LawOptions law;
    law.kind = laws::kind_of<laws::Harthong>;
    const auto r = engine::run_compaction(p4000, copper, law, o);
    log.out(fmt::format("{:>7} {:>9.2f} {:>9} {:>7} {:>8.2f} {:>7.1f} {:>10.2e} {:>10.2e}\n", threads,
                        r.wall_seconds, r.steps, r.tessellations, r.voronoi_seconds,
                        100 * r.voronoi_seconds / r.wall_seconds, r.rho_jump_max, r.rho_jump_rms));
  }
  log.write(dir, "skip");
}
