// Benchmark: what skipping unneeded work saves (32 lead spheres, six walls, isostatic to 0.95;
// and 2000 periodic spheres to 0.8): no tessellation for a law that does not read it,
// tessellation only on non-affine motion or volume change (against every 100 steps), none
// while every cell is certainly below rho0 (rho0 0.52 and 0.7, with and without), and
// neighbour lists rebuilt on displacement (against a near-zero skin that rebuilds about every
// step). Frictionless scenes carry no rotation or tangential state at all (nothing to time).
// Writes bench/logs/skip-DATE.txt. Usage: bench_skip [log folder]
#include <fmt/format.h>

#include "bench/bench_log.hpp"
#include "dem/engine.hpp"

using namespace densa;

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "bench/logs";
  bench::BenchLog log("bench_skip", "lead, six walls (32) or periodic (2000), isostatic, seed 1");
  log.out(fmt::format("{:<6} {:<34} {:>9} {:>9} {:>8} {:>8} {:>9} {:>7} {:>9} {:>10}\n", "N",
                      "setting", "seconds", "steps", "builds", "tess", "tess_s", "tess_%",
                      "skipped", "p_end_MPa"));
  const Material lead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "bench"};
  for (int n : {32, 2000}) {
    dem::PackOptions po;
    po.count = n;
    if (n > 32) {
      po.radius = 0.1e-3;
      po.density = 0.45;
      po.periodic = {true, true, true};
    }
    const auto p = dem::random_packing(po);
    struct Case {
      std::string name;
      laws::LawKind law;
      int every;
      double skin;
      double rho0 = laws::kDefaultRho0;
      bool skip_below_rho0 = true;
    };
    const auto H = laws::LawKind::harthong;
    for (const Case& c : {Case{"storakers (no tessellation)", laws::LawKind::storakers, 0, 0.2},
                          Case{"harthong default policy", H, 0, 0.2},
                          Case{"harthong no rho0 skip", H, 0, 0.2, laws::kDefaultRho0, false},
                          Case{"harthong rho0 0.7", H, 0, 0.2, 0.7},
                          Case{"harthong rho0 0.7 no rho0 skip", H, 0, 0.2, 0.7, false},
                          Case{"harthong tessellation every 100", H, 100, 0.2},
                          Case{"harthong skin 0.001 R", H, 0, 0.001}}) {
      dem::CompactionOptions o;
      o.rho_max = n > 32 ? 0.8 : 0.95;
      o.strain_per_step = n > 32 ? 1e-5 : 2e-6;
      o.voronoi_every = c.every;
      o.skin = c.skin;
      o.voronoi_skip_below_rho0 = c.skip_below_rho0;
      o.progress_seconds = 0;
      LawOptions law;
      law.kind = c.law;
      law.rho0 = c.rho0;
      const auto r = dem::run_compaction(p, lead, law, o);
      const auto& m = r.curve.back();
      log.out(fmt::format("{:<6} {:<34} {:>9.2f} {:>9} {:>8} {:>8} {:>9.2f} {:>7.1f} {:>9} {:>10.3f}\n",
                          n, c.name, r.wall_seconds, r.steps, r.neighbour_builds, r.tessellations,
                          r.voronoi_seconds, 100 * r.voronoi_seconds / r.wall_seconds,
                          r.refreshes_skipped,
                          (m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3e6));
    }
  }
  log.out("# skipped: steps on which the refresh policy asked for a tessellation that the rho0 "
          "bound made unnecessary (every cell certainly below rho0)\n");
  log.write(dir, "skip");
}
