// Benchmark: run time against error of the DEM compaction (32 lead spheres, R = 0.15 mm, 1 mm
// box, six walls, Harthong law as published, seed 1), isostatic and closed die to rho 0.95.
// Each setting changes one option from the defaults; its error is the largest relative
// deviation of the axial wall stress from a converged reference run (strain per step 5e-7,
// dt safety 0.1, tessellation at 1e-3 volume change or 0.002 R non-affine displacement) over
// rho in [0.6, 0.95]. Writes bench/logs/runtime-error-DATE.txt and a plot.
// Usage: bench_runtime_error [log folder]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fmt/format.h>
#include <fstream>
#include <functional>

#include "dem/engine/engine.hpp"
#include "dem/io/plot.hpp"
#include "bench/bench_log.hpp"

using namespace densa;

namespace {
struct Curve {
  std::vector<double> rho, szz;
  double seconds;
  long steps, tess;
};

Curve run(const Packing& p, const engine::CompactionOptions& o) {
  const Material lead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "bench"};
  LawOptions law;
  const auto r = engine::run_compaction(p, lead, law, o);
  Curve c{{}, {}, r.wall_seconds, r.steps, r.tessellations};
  for (const auto& m : r.curve) {
    c.rho.push_back(m.density);
    // axial stress: the z walls, or the Love-Weber stress of a periodic cell
    c.szz.push_back(p.periodic[2] ? m.love_weber[2] : 0.5 * (m.wall_stress[4] + m.wall_stress[5]));
  }
  return c;
}

double at(const Curve& c, double r) {
  for (std::size_t k = 1; k < c.rho.size(); ++k)
    if (c.rho[k - 1] <= r && r <= c.rho[k])
      return c.szz[k - 1] + (r - c.rho[k - 1]) / (c.rho[k] - c.rho[k - 1]) * (c.szz[k] - c.szz[k - 1]);
  return NAN;
}

// Largest relative deviation over [from, 0.95]; below rho 0.7 a loose periodic packing is not
// yet jammed (stress near zero, where a relative deviation means nothing).
// The defaults of a path, and the converged reference: a quarter of the strain per step, a
// third of the time step, tessellation at 1e-3 volume change or 0.002 R non-affine motion.
engine::CompactionOptions defaults(PathKind load) {
  engine::CompactionOptions o;
  o.loading = load;
  o.rho_max = 0.95;
  o.progress_seconds = 0;
  o.output_drho = 0.005;
  return o;
}

engine::CompactionOptions reference(PathKind load) {
  engine::CompactionOptions o = defaults(load);
  o.strain_per_step = 5e-7;
  o.dt_safety = 0.1;
  o.voronoi_volume = 1e-3;
  o.voronoi_displacement = 0.002;
  return o;
}

double deviation(const Curve& c, const Curve& ref, double from = 0.6) {
  double worst = 0.0;
  for (double r = from; r <= 0.95 + 1e-9; r += 0.01) worst = std::max(worst, std::abs(at(c, r) / at(ref, r) - 1));
  return worst;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "bench/logs";
  bench::BenchLog log("bench_runtime_error", "32 lead spheres, walls, Harthong, seed 1");
  auto out = [&](const std::string& s) { log.out(s); };
  out(fmt::format("{:<10} {:<28} {:>10} {:>10} {:>8} {:>12}\n", "path", "setting", "seconds", "steps",
                  "tess", "max_dev"));
  engine::PackOptions po;
  const auto packing = engine::random_packing(po);
  using Tweak = std::function<void(engine::CompactionOptions&)>;
  const std::vector<std::pair<std::string, Tweak>> settings{
      {"default", [](auto&) {}},
      {"strain_per_step=1e-6", [](auto& o) { o.strain_per_step = 1e-6; }},
      {"strain_per_step=5e-6", [](auto& o) { o.strain_per_step = 5e-6; }},
      {"strain_per_step=2e-5", [](auto& o) { o.strain_per_step = 2e-5; }},
      {"dt_safety=0.1", [](auto& o) { o.dt_safety = 0.1; }},
      {"dt_safety=0.6", [](auto& o) { o.dt_safety = 0.6; }},
      {"mass_scale=100", [](auto& o) { o.mass_scale = 100; }},
      {"local_damping=0.3", [](auto& o) { o.local_damping = 0.3; }},
      {"local_damping=0.9", [](auto& o) { o.local_damping = 0.9; }},
      {"voronoi_displacement=0.005", [](auto& o) { o.voronoi_displacement = 0.005; }},
      {"voronoi_displacement=0.1", [](auto& o) { o.voronoi_displacement = 0.1; }},
      {"voronoi_displacement=1", [](auto& o) { o.voronoi_displacement = 1.0; }},
      {"voronoi_volume=0.005", [](auto& o) { o.voronoi_volume = 0.005; }},
      {"voronoi_volume=0.1", [](auto& o) { o.voronoi_volume = 0.1; }},
      {"no first-order update", [](auto& o) { o.voronoi_predict = false; }},
      {"old policy 0.1 R 2 % scaled", [](auto& o) {
         o.voronoi_predict = false;
         o.voronoi_displacement = 0.1;
         o.voronoi_volume = 0.02;
       }},
      {"voronoi_every=1000", [](auto& o) { o.voronoi_every = 1000; }},
  };
  io::PlotSpec spec{"DEM run time against error (32 lead spheres, Harthong)", "wall time [s]",
                    "max relative deviation of szz from the reference, rho 0.6-0.95", true, {}};
  for (auto load : {PathKind::isostatic, PathKind::die}) {
    const std::string path = load == PathKind::isostatic ? "isostatic" : "die";
    const engine::CompactionOptions base = defaults(load), ref_opt = reference(load);
    const Curve ref = run(packing, ref_opt);
    out(fmt::format("{:<10} {:<28} {:>10.2f} {:>10} {:>8} {:>12}\n", path, "reference", ref.seconds,
                    ref.steps, ref.tess, "0"));
    io::PlotSeries ser{path, {}, {}, "points pt 7 ps 1.2"};
    for (const auto& [name, tweak] : settings) {
      auto o = base;
      tweak(o);
      const Curve c = run(packing, o);
      const double dev = deviation(c, ref);
      out(fmt::format("{:<10} {:<28} {:>10.2f} {:>10} {:>8} {:>12.4f}\n", path, name, c.seconds, c.steps,
                      c.tess, dev));
      ser.x.push_back(c.seconds);
      ser.y.push_back(std::max(dev, 1e-6));
    }
    spec.series.push_back(ser);
  }
  // 32-sphere compactions are chaotic (sudden rearrangements): single runs with any changed
  // option can differ from the reference as much as one seed from another. What a user can
  // rely on is a statistic: the mean curve of the default runs against the mean of the
  // reference runs over the same seeds, and a larger periodic packing (400 spheres), where
  // the packing itself averages.
  out("\n# seed averages (32 spheres, walls, seeds 1-4) and 400 periodic spheres (seed 1)\n");
  out(fmt::format("{:<10} {:<22} {:<12} {:>10} {:>12} {:>14}\n", "path", "scene", "setting",
                  "seconds", "max_dev", "seed_spread"));
  auto mean_curve = [](const std::vector<Curve>& cs) {
    Curve m{{}, {}, 0.0, 0, 0};
    for (double r = 0.6; r <= 0.95 + 1e-9; r += 0.01) {
      double sum = 0.0;
      for (const auto& c : cs) sum += at(c, r);
      m.rho.push_back(r);
      m.szz.push_back(sum / double(cs.size()));
    }
    for (const auto& c : cs) m.seconds += c.seconds;
    return m;
  };
  engine::PackOptions big;
  big.count = 400;
  big.density = 0.5;
  big.periodic = {true, true, true};
  const auto packing_400 = engine::random_packing(big);
  for (auto load : {PathKind::isostatic, PathKind::die}) {
    const std::string path = load == PathKind::isostatic ? "isostatic" : "die";
    const engine::CompactionOptions base = defaults(load), ref_opt = reference(load);
    std::vector<Curve> refs, defs;
    for (unsigned seed = 1; seed <= 4; ++seed) {
      engine::PackOptions ps;
      ps.seed = seed;
      const auto p = engine::random_packing(ps);
      refs.push_back(run(p, ref_opt));
      defs.push_back(run(p, base));
    }
    const Curve ref_mean = mean_curve(refs), def_mean = mean_curve(defs);
    double spread = 0.0;  // the largest deviation of one seed's reference from the mean
    for (const auto& c : refs) spread = std::max(spread, deviation(c, ref_mean));
    double single = 0.0;
    for (std::size_t k = 0; k < refs.size(); ++k) single = std::max(single, deviation(defs[k], refs[k]));
    out(fmt::format("{:<10} {:<22} {:<12} {:>10.2f} {:>12.4f} {:>14.4f}\n", path, "32 walls, 4 seeds",
                    "reference", ref_mean.seconds, 0.0, spread));
    out(fmt::format("{:<10} {:<22} {:<12} {:>10.2f} {:>12.4f} {:>14}\n", path, "32 walls, 4 seeds",
                    "default", def_mean.seconds, deviation(def_mean, ref_mean), "-"));
    out(fmt::format("{:<10} {:<22} {:<12} {:>10} {:>12.4f} {:>14}\n", path, "32 walls, worst seed",
                    "default", "-", single, "-"));
    const Curve ref = run(packing_400, ref_opt), def = run(packing_400, base);
    out(fmt::format("{:<10} {:<22} {:<12} {:>10.2f} {:>12.4f} {:>14}\n", path, "400 periodic",
                    "reference", ref.seconds, 0.0, "-"));
    out(fmt::format("{:<10} {:<22} {:<12} {:>10.2f} {:>12.4f} {:>14}\n", path, "400 periodic",
                    "default", def.seconds, deviation(def, ref, 0.7), "-"));
  }
  out("# max_dev: largest relative deviation of szz from the (mean) reference over rho 0.6-0.95 "
      "(400 periodic: 0.7-0.95, unjammed below); "
      "seed_spread: largest deviation of one seed's reference from the mean reference\n");
  const std::string written = log.write(dir, "runtime-error");
  io::plot(written.substr(0, written.size() - 4) + ".png", spec);  // beside its log, same name
}
