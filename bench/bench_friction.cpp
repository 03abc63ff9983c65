// Benchmark: what friction costs per contact-step. The same scene (4000 copper spheres, Hertz,
// periodic isotropic compaction from rho 0.45 to 0.72, one thread, seed 1) frictionless and with
// mu = 0.3 between particles; wall time per contact-step in a loose and a dense band and
// their ratio (target of issue #13: below 1.6). The frictional run jams at another density and
// with fewer contacts, so the cost is per contact-step, not per run. Writes
// bench/logs/friction-DATE.txt. Usage: bench_friction [log folder] [N]
#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/bench_log.hpp"
#include "dem/engine/engine.hpp"
#include "dem/engine/tangential_lanes.hpp"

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
  // The frictional run's cost depends on the vector width the tangential lanes run at.
  out(fmt::format("# tangential lanes: {} (the widest of this processor's: {}; DENSA_LANES picks another)\n",
                  engine::tangential_lanes_in_use().name, engine::tangential_lanes_variants().front().name));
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
  // One run: the loose band rho 0.46-0.52 (a few contacts per particle, after the start-up) and
  // the dense one 0.68-0.72.
  struct Run {
    std::vector<Band> bands;
    long steps = 0;
    double seconds = 0.0;
  };
  auto run_once = [&](double mu) {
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
    Run run;
    const double t0 = now();
    run.steps = engine::run_compaction(packing, copper, law, o, hooks).steps;
    run.seconds = now() - t0;
    for (int b = 0; b < 2; ++b) {
      const double lo = b == 0 ? 0.46 : 0.68, hi = b == 0 ? 0.52 : 0.72 + 1e-9;
      std::size_t first = 0, last = 0;
      for (std::size_t k = 0; k < t.size(); ++k) {
        if (rho[k] >= lo && first == 0) first = k;
        if (rho[k] <= hi) last = k;
      }
      double contact_steps = 0.0, zz = 0.0;
      for (std::size_t k = first + 1; k <= last; ++k)
        contact_steps += 0.25 * (z[k] + z[k - 1]) * n * double(step[k] - step[k - 1]);
      for (std::size_t k = first; k <= last; ++k) zz += z[k] / double(last - first + 1);
      const double particle_steps = double(n) * double(step[last] - step[first]);
      run.bands.push_back({(t[last] - t[first]) / contact_steps * 1e9, (t[last] - t[first]) / particle_steps * 1e9,
                           zz, rho[first], rho[last]});
    }
    return run;
  };
  // Frictionless and frictional in turn, six times: the fastest of each band is kept (the
  // machine's noise only slows), and drift in its speed touches both alike. Each round runs
  // pinned to the next processor the program may use: this VM's two differ by up to a third
  // for minutes at a time, and a ratio of two unpinned runs could read one processor against
  // the other.
  const std::array<double, 2> mus{0.0, 0.3};
  std::array<Run, 2> best;
  for (int rep = 0; rep < 6; ++rep)
    for (int k = 0; k < 2; ++k) {
      const bench::PinnedTo pin(rep);
      const Run r = run_once(mus[k]);
      if (rep == 0) {
        best[k] = r;
        continue;
      }
      best[k].seconds = std::min(best[k].seconds, r.seconds);
      for (int b = 0; b < 2; ++b)
        if (r.bands[b].ns_per_contact_step < best[k].bands[b].ns_per_contact_step) best[k].bands[b] = r.bands[b];
    }
  for (int k = 0; k < 2; ++k)
    for (int b = 0; b < 2; ++b) {
      const Band& B = best[k].bands[b];
      const Band& base = best[0].bands[b];
      out(fmt::format("{:>5.2f} {:>12} {:>6.2f} {:>16.2f} {:>6.2f} {:>17.2f} {:>6.2f} {:>7} {:>8.2f}\n", mus[k],
                      fmt::format("{:.3f}-{:.3f}", B.rho_lo, B.rho_hi), B.z, B.ns_per_contact_step,
                      B.ns_per_contact_step / base.ns_per_contact_step, B.ns_per_particle_step,
                      B.ns_per_particle_step / base.ns_per_particle_step, best[k].steps, best[k].seconds));
    }
  out("# ratio: against the frictionless run's same band; Z: pair contacts per particle (mean over the "
      "band); the fastest of six alternated runs per band, each round pinned to the next processor; run_s: the fastest whole run\n");
  log.write(dir, "friction");
}
