// Benchmark: die-wall friction against Janssen / Shaxby-Evans (dem/engine/janssen.hpp: the
// scene, shared with tests/dem/test_friction.cpp). For mu_w = 0.1, 0.2, 0.3 over seeds: the
// bottom/top punch stress ratio at the end of the compression against exp(-4 mu K H / W), with
// K measured in the same run and mu either the nominal mu_w or the wall friction actually
// mobilised (mu_m); per mu_w the mean and the spread over the seeds of ratio / prediction - 1:
// the scatter the test's tolerance is set against. Writes bench/logs/janssen-DATE.txt.
// Usage: bench_janssen [log folder] [spheres] [seeds] [rho_max] [particle friction] [strain/step]
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "bench/bench_log.hpp"
#include "dem/engine/janssen.hpp"

using namespace densa;

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "bench/logs";
  engine::JanssenScene scene;
  if (argc > 2) scene.count = std::atoi(argv[2]);
  const int seeds = argc > 3 ? std::atoi(argv[3]) : 5;
  if (argc > 4) scene.rho_max = std::atof(argv[4]);
  if (argc > 5) scene.friction = std::atof(argv[5]);
  if (argc > 6) scene.strain_per_step = std::atof(argv[6]);
  bench::BenchLog log("bench_janssen", scene.describe());
  auto out = [&](const std::string& s) { log.out(s); };
  out(fmt::format("{:>5} {:>5} {:>7} {:>7} {:>8} {:>8} {:>10} {:>9} {:>9} {:>9} {:>9} {:>7}\n", "mu_w", "seed",
                  "K", "H/W", "ratio", "mu_m", "mu_m/mu_w", "pred_mu_w", "dev_mu_w", "pred_mu_m", "dev_mu_m",
                  "run_s"));
  struct Tally {
    double sum = 0.0, sum2 = 0.0, worst = 0.0;
    void add(double d) {
      sum += d;
      sum2 += d * d;
      worst = std::max(worst, std::abs(d));
    }
    std::string line(int n) const {
      const double mean = sum / n, sd = n > 1 ? std::sqrt(std::max(0.0, sum2 - n * mean * mean) / (n - 1)) : 0.0;
      return fmt::format("mean {:+.4f}, standard deviation {:.4f}, largest |dev| {:.4f}", mean, sd, worst);
    }
  };
  for (double mu_w : {0.1, 0.2, 0.3}) {
    Tally nominal, mobilised;
    for (int seed = 1; seed <= seeds; ++seed) {
      const engine::JanssenRun j = engine::janssen_run(scene, mu_w, unsigned(seed));
      const double dev = j.ratio / j.predicted - 1.0, dev_m = j.ratio / j.predicted_mobilised - 1.0;
      nominal.add(dev);
      mobilised.add(dev_m);
      out(fmt::format("{:>5.2f} {:>5} {:>7.4f} {:>7.4f} {:>8.4f} {:>8.4f} {:>10.4f} {:>9.4f} {:>+9.4f} {:>9.4f} "
                      "{:>+9.4f} {:>7.2f}\n",
                      mu_w, seed, j.k, j.aspect, j.ratio, j.mu_mobilised, j.mu_mobilised / mu_w, j.predicted,
                      dev, j.predicted_mobilised, dev_m, j.seconds));
    }
    out(fmt::format("# mu_w {:.2f} over {} seeds: dev_mu_w {}; dev_mu_m {}\n", mu_w, seeds, nominal.line(seeds),
                    mobilised.line(seeds)));
  }
  out("# dev: measured bottom/top ratio over exp(-4 mu K H / W), minus 1; mu_m: the die walls' mean "
      "|tau_z| over their mean normal stress (the friction mobilised)\n");
  log.write(dir, "janssen");
}
