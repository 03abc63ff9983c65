// Benchmark: what friction costs per contact-step. The same scene (4000 copper spheres, Hertz,
// periodic isotropic compaction from rho 0.45 to 0.72, one thread, seed 1) frictionless and with
// mu = 0.3 between particles; wall time per contact-step in the loose and the dense band and
// their ratio (target of issue #13: below 1.6). The frictional run jams at another density and
// with fewer contacts, so the cost is per contact-step, not per run. Writes
// bench/logs/friction-DATE.txt. Usage: bench_friction [log folder] [N]
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/bench_log.hpp"
#include "dem/engine/engine.hpp"

using namespace densa;

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
struct Band {
  double ns_per_contact_step = 0.0, ns_per_particle_step = 0.0, z = 0.0, rho_lo = 0.0, rho_hi = 0.0;
};
}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "bench/logs";
  const int n = argc > 2 ? std::atoi(argv[2]) : 4000;
  bench::BenchLog log("bench_friction",
                      fmt::format("{} copper spheres, Hertz, periodic isotropic compaction from rho "
                                  "0.45 to 0.72, strain 5e-5 a step, 1 thread; seed 1",
                                  n));
  auto out = [&](const std::string& s) { log.out(s); };
  const Material copper{"copper", 500e6, 3.33, 120e9, 0.34, 8960, "bench"};
  engine::PackOptions po;
  po.count = n;
  po.radius = 0.1e-3;
  po.density = 0.45;
  po.periodic = {true, true, true};
  const auto packing = engine::random_packing(po);
  LawOptions law;
  law.kind = laws::kind_of<laws::Hertz>;
  out(fmt::format("{:>5} {:>12} {:>6} {:>16} {:>6} {:>17} {:>6} {:>7} {:>8}\n", "mu", "band", "Z",
                  "ns/contact-step", "ratio", "ns/particle-step", "ratio", "steps", "run_s"));
  std::vector<Band> base;
  for (double mu : {0.0, 0.3}) {
    engine::CompactionOptions o;
    o.rho_max = 0.72;
    o.strain_per_step = 5e-5;
    o.output_drho = 0.01;
    o.friction = mu;
    o.progress_seconds = 0;
    std::vector<double> t, z, rho;
    std::vector<long> step;
    engine::RunHooks hooks;
    hooks.on_measure = [&](const engine::Measurement& m, const auto&, const auto&, const auto&) {
      t.push_back(now());
      step.push_back(m.step);
      z.push_back(m.coordination);
      rho.push_back(m.density);
    };
    const double t0 = now();
    const auto r = engine::run_compaction(packing, copper, law, o, hooks);
    const double run = now() - t0;
    // The loose band: the first interval with contacts; the dense band: the last one.
    std::vector<Band> bands;
    for (std::size_t k = 1; k < t.size(); ++k) {
      const double zz = 0.5 * (z[k] + z[k - 1]);
      const double contact_steps = 0.5 * zz * n * double(step[k] - step[k - 1]);
      if (!(zz > 0.5) || (k + 1 != t.size() && !bands.empty())) continue;
      const double particle_steps = double(n) * double(step[k] - step[k - 1]);
      bands.push_back({(t[k] - t[k - 1]) / contact_steps * 1e9, (t[k] - t[k - 1]) / particle_steps * 1e9,
                       zz, rho[k - 1], rho[k]});
    }
    if (mu == 0.0) base = bands;
    for (std::size_t b = 0; b < bands.size(); ++b) {
      const auto& B = bands[b];
      const bool has = b < base.size();
      out(fmt::format("{:>5.2f} {:>12} {:>6.2f} {:>16.2f} {:>6.2f} {:>17.2f} {:>6.2f} {:>7} {:>8.2f}\n", mu,
                      fmt::format("{:.3f}-{:.3f}", B.rho_lo, B.rho_hi), B.z, B.ns_per_contact_step,
                      has ? B.ns_per_contact_step / base[b].ns_per_contact_step : 0.0,
                      B.ns_per_particle_step,
                      has ? B.ns_per_particle_step / base[b].ns_per_particle_step : 0.0, r.steps, run));
    }
  }
  out("# ratio: against the frictionless run's band of the same rank (first band with Z > 0.5, "
      "last band); Z: pair contacts per particle\n");
  log.write(dir, "friction");
}
