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

#include "dem/engine.hpp"
#include "dem/io/plot.hpp"
#include "bench/bench_log.hpp"

using namespace densa;

namespace {
struct Curve {
  std::vector<double> rho, szz;
  double seconds;
  long steps, tess;
};

Curve run(const dem::Packing& p, const dem::CompactionOptions& o) {
  const Material lead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "bench"};
  LawOptions law;
  const auto r = dem::run_compaction(p, lead, law, o);
  Curve c{{}, {}, r.wall_seconds, r.steps, r.tessellations};
  for (const auto& m : r.curve) {
    c.rho.push_back(m.density);
    c.szz.push_back(0.5 * (m.wall_stress[4] + m.wall_stress[5]));
  }
  return c;
}

double at(const Curve& c, double r) {
  for (std::size_t k = 1; k < c.rho.size(); ++k)
    if (c.rho[k - 1] <= r && r <= c.rho[k])
      return c.szz[k - 1] + (r - c.rho[k - 1]) / (c.rho[k] - c.rho[k - 1]) * (c.szz[k] - c.szz[k - 1]);
  return NAN;
}

double deviation(const Curve& c, const Curve& ref) {
  double worst = 0.0;
  for (double r = 0.6; r <= 0.95 + 1e-9; r += 0.01) worst = std::max(worst, std::abs(at(c, r) / at(ref, r) - 1));
  return worst;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "bench/logs";
  bench::BenchLog log("bench_runtime_error", "32 lead spheres, walls, Harthong, seed 1");
  auto out = [&](const std::string& s) { log.out(s); };
  out(fmt::format("{:<10} {:<28} {:>10} {:>10} {:>8} {:>12}\n", "path", "setting", "seconds", "steps",
                  "tess", "max_dev"));
  dem::PackOptions po;
  const auto packing = dem::random_packing(po);
  using Tweak = std::function<void(dem::CompactionOptions&)>;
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
      {"voronoi_volume=0.005", [](auto& o) { o.voronoi_volume = 0.005; }},
      {"voronoi_volume=0.1", [](auto& o) { o.voronoi_volume = 0.1; }},
      {"voronoi_every=1000", [](auto& o) { o.voronoi_every = 1000; }},
  };
  io::PlotSpec spec{"DEM run time against error (32 lead spheres, Harthong)", "wall time [s]",
                    "max relative deviation of szz from the reference, rho 0.6-0.95", true, {}};
  for (auto load : {dem::Loading::isostatic, dem::Loading::die}) {
    const std::string path = load == dem::Loading::isostatic ? "isostatic" : "die";
    dem::CompactionOptions base;
    base.loading = load;
    base.rho_max = 0.95;
    base.progress_seconds = 0;
    base.output_drho = 0.005;
    auto ref_opt = base;
    ref_opt.strain_per_step = 5e-7;
    ref_opt.dt_safety = 0.1;
    ref_opt.voronoi_volume = 1e-3;
    ref_opt.voronoi_displacement = 0.002;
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
  log.write(dir, "runtime-error");
  io::plot(fmt::format("{}/runtime-error-{}.png", dir, log.date()), spec);
}
