// Benchmark: DEM throughput (particle-steps and contact-steps per second) against N, loose and
// dense, frictionless Hertz, periodic isotropic compaction, 1 and 2 threads; the cost of one
// power-Voronoi tessellation (loose and dense) against N; peak memory; the host's two-thread
// ceiling (each processor's one-thread rate, alone and busy) beside the two-thread rows.
// N = 1000 x 4^k up to the largest N, plus 1e5 and 1e6 when the largest N reaches them.
// Writes bench/logs/dem-DATE.txt.
// Usage: bench_dem [log folder] [largest N] [one N alone, first 400 steps]
#include <fmt/format.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>

#include "bench/bench_log.hpp"
#include "dem/engine/engine.hpp"
#include "dem/voronoi/voronoi.hpp"

using namespace densa;

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
long peak_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "bench/logs";
  const int n_max = argc > 2 ? std::atoi(argv[2]) : 16000;
  // A third argument N measures that size alone over its first 400 steps (loose bands only,
  // for sizes where a whole compaction takes too long) and writes dem-large-DATE.txt.
  const int only = argc > 3 ? std::atoi(argv[3]) : 0;
  bench::BenchLog log("bench_dem",
                      "copper Hertz, frictionless, periodic isotropic compaction "
                      "from rho 0.45, 1 and 2 threads; seed 1");
  auto out = [&](const std::string& s) { log.out(s); };
  out(fmt::format("{:>7} {:>3} {:>4} {:>10} {:>14} {:>14} {:>8} {:>10} {:>10} {:>11} {:>12} {:>10}\n",
                  "N", "thr", "sort", "band", "part-steps/s", "contact-st/s", "Z", "tess_ms", "tess_d_ms",
                  "tess/run_%", "peak_MiB", "B/part"));
  const Material copper{"copper", 500e6, 3.33, 120e9, 0.34, 8960, "bench"};
  std::vector<int> sizes;
  for (int n = 1000; n <= n_max; n *= 4) sizes.push_back(n);
  if (n_max >= 100000) sizes.push_back(100000);
  if (n_max >= 1000000) sizes.push_back(1000000);
  if (only > 0) sizes = {only};
  for (int n : sizes) {
    const double tp = now();
    engine::PackOptions po;
    po.count = n;
    po.radius = 0.1e-3;
    po.density = 0.45;
    po.periodic = {true, true, true};
    const auto packing = engine::random_packing(po);
    out(fmt::format("# {} spheres packed (densa pack's packer, density 0.45, periodic) in {:.1f} s\n",
                    packing.centres.size(), now() - tp));
    // (threads, sorted): the unsorted run shows what the spatial sort of the particles saves.
    std::vector<std::pair<int, bool>> runs{{1, true}, {2, true}};
    if (n >= 16000 && only == 0) runs.emplace_back(1, false);
    // Each row the best of `reps` alternated runs of every configuration (the fastest band, the
    // shortest tessellation): this VM's processors change speed for minutes at a time, and one
    // run of each read the two-thread ratio anywhere from 1.1 to 1.8 within an hour. The
    // one-thread runs take the processors in turn (pinned), so that their best is the faster
    // processor's and a two-thread ratio is not read against the slower one. 64000 and 1e5
    // take two rounds (a single one read 1e5's ratio 1.45 to 1.76 on different days).
    const int reps = only != 0 ? 1 : n <= 16000 ? 4 : n <= 100000 ? 2 : 1;
    struct Band {
      std::string name;
      double part_steps = 0, contact_steps = 0, z = 0;
    };
    struct Row {
      Band loose, dense;
      double tess_ms = 1e30, tess_dense_ms = 1e30, tess_pct = 0;
      double step_seconds = 0;  // the run's mean time a step
      engine::StageSeconds stages;  // of the run with the shortest wall time
      double wall = 0;              // its wall time, the dense tessellation (in the hook) left out
    };
    // One run: its fastest loose and dense bands; with `tess`, the two tessellations too.
    auto measure = [&](int threads, bool sorted, bool tess) {
      Row row;
      // One tessellation of the loose packing, on the run's threads.
      const double t0 = now();
      if (tess)
        voronoi::power_cells(packing.centres, packing.radii, {packing.lo, packing.hi, packing.periodic},
                             {.threads = threads});
      row.tess_ms = (now() - t0) * 1e3;
      double tess_dense_ms = 0.0;
      engine::CompactionOptions o;
      o.threads = threads;
      o.sort_particles = sorted;
      o.rho_max = 0.72;
      o.strain_per_step = 5e-5;
      o.output_drho = only > 0 ? 0.01 : 0.05;
      if (only > 0) o.max_steps = 400;
      o.progress_seconds = 0;
      LawOptions law;
      law.kind = laws::kind_of<laws::Hertz>;
      std::vector<std::pair<double, long>> marks;  // (wall time, step) at each measurement
      std::vector<double> coord, dens;
      engine::RunHooks hooks;
      hooks.on_measure = [&](const engine::Measurement& m, const auto& x, const auto& r, const auto&) {
        marks.emplace_back(now(), m.step);
        coord.push_back(m.coordination);
        dens.push_back(m.density);
        // One tessellation of the dense state (cube box from the origin), outside the timing.
        if (tess && sorted && m.density >= o.rho_max) {
          const double L = std::cbrt(packing.solid_volume() / m.density);
          std::vector<Eigen::Vector3d> w = x;
          for (auto& q : w)
            for (int a = 0; a < 3; ++a) q[a] -= L * std::floor(q[a] / L);
          const double t2 = now();
          voronoi::power_cells(w, r, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(L), packing.periodic},
                               {.threads = threads});
          tess_dense_ms = (now() - t2) * 1e3;  // after the last mark: not in any band
        }
      };
      const double t1 = now();
      const engine::CompactionResult res = engine::run_compaction(packing, copper, law, o, hooks);
      const double run = now() - t1 - tess_dense_ms * 1e-3;
      row.stages = res.stages;
      row.stages.output -= tess_dense_ms * 1e-3;  // the hook's tessellation ran in the output stage
      row.wall = res.wall_seconds - tess_dense_ms * 1e-3;
      for (std::size_t k = 1; k < marks.size(); ++k) {
        const bool loose = k == 1, dense = k + 1 == marks.size();
        if (!loose && !dense) continue;
        const double dt = marks[k].first - marks[k - 1].first;
        const double steps = double(marks[k].second - marks[k - 1].second);
        const double z = 0.5 * (coord[k] + coord[k - 1]);
        Band& band = loose ? row.loose : row.dense;
        if (n * steps / dt > band.part_steps)
          band = {fmt::format("{:.2f}-{:.2f}", dens[k - 1], dens[k]), n * steps / dt, 0.5 * z * n * steps / dt, z};
      }
      row.tess_dense_ms = tess_dense_ms;
      row.step_seconds = run / double(marks.back().second);
      return row;
    };
    auto keep_best = [](Row& best_row, const Row& row) {
      for (auto [b, r] : {std::pair{&best_row.loose, &row.loose}, std::pair{&best_row.dense, &row.dense}})
        if (r->part_steps > b->part_steps) *b = *r;
      best_row.tess_ms = std::min(best_row.tess_ms, row.tess_ms);
      best_row.tess_dense_ms = std::min(best_row.tess_dense_ms, row.tess_dense_ms);
      // The shortest tessellations against the latest run's steps.
      best_row.tess_pct = 100 * std::max(best_row.tess_ms, best_row.tess_dense_ms) * 1e-3 / (row.step_seconds * 2000);
      if (best_row.wall == 0 || row.wall < best_row.wall) {
        best_row.stages = row.stages;
        best_row.wall = row.wall;
      }
    };
    // The host's two-thread ceiling: the one-thread run on each processor alone (the runs
    // pinned in turn), and two copies of it at once, one pinned to each of two processors.
    // Their summed rate against the best one-thread run is what a split of one run over two
    // threads could reach now if it cost nothing and followed the processors' speeds. This
    // VM's processors differ on this scene at times, alone as much as busy (cpu0 0.71 of cpu1
    // in one hour, 1.00 in another), where the fixed loops of the log's processor lines read
    // them alike; two copies hold twice the data, so they also show the caches' contention,
    // and on one core's two hardware threads the pipes they share (the log's SIMD chains line).
    const std::vector<int> cpus = bench::allowed_cpu_list();  // before any pinning
    const bool pair = reps > 1 && cpus.size() >= 2;
    Row pair_rows[2];
    Row alone_rows[2];  // the one-thread sorted run's best on each processor
    std::vector<Row> best(runs.size());
    for (int rep = 0; rep < reps; ++rep) {
      for (std::size_t ri = 0; ri < runs.size(); ++ri) {
        const int threads = runs[ri].first;
        const bench::PinnedTo pin(threads == 1 && reps > 1 ? rep : -1);
        const Row row = measure(threads, runs[ri].second, true);
        keep_best(best[ri], row);
        // PinnedTo(rep) takes processor rep % count of the allowed ones: the first two's bests.
        const std::size_t which = static_cast<std::size_t>(rep) % cpus.size();
        if (ri == 0 && pin.pinned() && which < 2) keep_best(alone_rows[which], row);
      }
      if (!pair) continue;
      Row copy[2];
      std::thread other([&] {
        const bench::PinnedTo pin(1);
        copy[1] = measure(1, true, false);
      });
      {
        const bench::PinnedTo pin(0);
        copy[0] = measure(1, true, false);
      }
      other.join();
      for (int c = 0; c < 2; ++c) keep_best(pair_rows[c], copy[c]);
    }
    for (std::size_t ri = 0; ri < runs.size(); ++ri) {
      const Row& row = best[ri];
      for (const Band* band : {&row.loose, &row.dense}) {
        if (band->name.empty()) continue;
        out(fmt::format("{:>7} {:>3} {:>4} {:>10} {:>14.3e} {:>14.3e} {:>8.2f} {:>10.1f} {:>10.1f} "
                        "{:>11.2f} {:>12.1f} {:>10.0f}\n",
                        n, runs[ri].first, runs[ri].second ? "yes" : "no", band->name, band->part_steps,
                        band->contact_steps, band->z, row.tess_ms, row.tess_dense_ms, row.tess_pct,
                        double(peak_kib()) / 1024.0, double(peak_kib()) * 1024.0 / n));
      }
    }
    if (runs.size() >= 2 && best[0].wall > 0 && best[1].wall > 0) {
      // Where the time goes on one thread and on two: what a two-thread ratio is made of.
      const engine::StageSeconds &a = best[0].stages, &b = best[1].stages;
      auto stage = [](const char* name, double one, double two) {
        return fmt::format("{} {:.3f} / {:.3f} ({:.2f})", name, one, two, two > 0 ? one / two : 0.0);
      };
      const double other_a = best[0].wall - a.sum(), other_b = best[1].wall - b.sum();
      out(fmt::format("# {} spheres, seconds of the fastest run in each stage, 1 thread / 2 threads (ratio): {}, "
                      "{}, {}, {}; whole run {:.3f} / {:.3f} ({:.2f})\n",
                      n, stage("forces and integration", a.forces + a.integration, b.forces + b.integration),
                      stage("neighbours", a.neighbours, b.neighbours),
                      stage("output and boundary", a.output + a.boundary, b.output + b.boundary),
                      stage("other", other_a, other_b), best[0].wall, best[1].wall, best[0].wall / best[1].wall));
    }
    if (pair) {
      // Each processor's rate against the best one-thread run, loose / dense.
      const Row& one = best[0];
      auto part = [&](const Row& r) {
        return fmt::format("{:.2f} / {:.2f}", r.loose.part_steps / one.loose.part_steps,
                           r.dense.part_steps / one.dense.part_steps);
      };
      auto sum = [&](const Row* r, bool dense) {
        return ((dense ? r[0].dense : r[0].loose).part_steps + (dense ? r[1].dense : r[1].loose).part_steps) /
               (dense ? one.dense : one.loose).part_steps;
      };
      out(fmt::format("# {} spheres, the one-thread run on each processor, loose / dense, against the best: "
                      "alone cpu{} {}, cpu{} {}; two copies at once cpu{} {}, cpu{} {}\n",
                      n, cpus[0], part(alone_rows[0]), cpus[1], part(alone_rows[1]), cpus[0], part(pair_rows[0]),
                      cpus[1], part(pair_rows[1])));
      out(fmt::format("# {} spheres, the host's two-thread ceiling (the two processors' rates summed): {:.2f} / "
                      "{:.2f} alone, {:.2f} / {:.2f} at once; two threads reach {:.2f} / {:.2f}\n",
                      n, sum(alone_rows, false), sum(alone_rows, true), sum(pair_rows, false), sum(pair_rows, true),
                      best[1].loose.part_steps / one.loose.part_steps, best[1].dense.part_steps / one.dense.part_steps));
      out(log.shared_core_line());
    }
    if (reps > 1)
      out(fmt::format("# {} spheres: each row the best of {} alternated runs (fastest band, shortest "
                      "tessellation); one-thread runs pinned to each processor in turn\n", n, reps));
  }
  out("# tess_ms, tess_d_ms: one tessellation of the loose packing and of the final dense state, "
      "on the row's threads (unsorted rows: no dense one)\n");
  out("# tess/run_%: the larger of the two against 2000 steps of the run (a refresh every 2000 "
      "steps)\n");
  out("# sort: particles stored in spatial order (layers, each in 2-D Morton order; default) or in the "
      "packer's random order\n");
  out("# peak_MiB, B/part: the process's peak RSS once a size's runs are done (packer and "
      "tessellations included)\n");
  out("# thr: threads (the engine's team) of every per-particle and per-contact pass and of the tessellation's "
      "cells (voro++ backend, with the derivatives the engine uses)\n");
  if (only > 0) out("# first 400 steps only (third argument): the bands are loose\n");
  log.write(dir, only > 0 ? "dem-large" : "dem");
}
