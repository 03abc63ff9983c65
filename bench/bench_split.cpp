// Benchmark: the most a step split between two threads can gain on this host. A fixed step of
// arithmetic (no shared data, so no memory traffic of its own) is run on one thread, then split
// in halves, one thread pinned to each processor, with what every split of the DEM step has
// on top of the work: a barrier after the force half-step and after the integration half-step,
// and each step's boundary crossing the cores, interleaved with the work and prefetched:
//   force half-step:       each thread reads the other's boundary positions and writes the
//                          rows of the other's particles its contacts reach;
//   integration half-step: each thread reads the rows the other wrote for its particles and
//                          writes its boundary positions.
// The one-thread run makes the same reads and writes in its own cache. So the two-thread /
// one-thread ratio here bounds any layout of the real step with that boundary from above.
// Defaults are the bench scene's (4000 spheres to rho 0.72, bench/README.md): 280 us a step on
// one thread, a third of each half's 2000 particles read by the other thread (667 positions of
// 24 bytes: 250 cache lines; 667 rows of 64 bytes: 667 lines).
// Writes bench/logs/split-DATE.txt.
// Usage: bench_split [log folder] [step us] [position lines] [row lines] [steps]
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_log.hpp"

using namespace densa;

namespace {

struct alignas(64) Line {
  double v[8];
};

// `iters` rounds of 8 independent chains; evenly among them, reads the lines of `in` (into a
// sum off the chains' path, as a force pass uses a position) and writes those of `out`, each
// prefetched 16 lines ahead.
[[gnu::noipa]] double work(long iters, const Line* in, long n_in, Line* out, long n_out, double seed) {
  double a[8];
  for (int q = 0; q < 8; ++q) a[q] = seed + q;
  const long touches = std::max(n_in, n_out);
  const long stride = touches > 0 ? std::max(1L, iters / touches) : iters + 1;
  long l = 0, next = 0;
  double side = 0.0;
  for (long k = 0; k < iters; ++k) {
    for (double& x : a) x = x * 0.9999999 + 1e-7;
    if (k == next && l < touches) {
      next += stride;
      if (l < n_in) {
        side += in[l].v[0];
        if (l + 16 < n_in) __builtin_prefetch(&in[l + 16]);
      }
      if (l < n_out) {
        out[l].v[0] = a[0];
        out[l].v[1] = a[1];
        out[l].v[2] = a[2];
        if (l + 16 < n_out) __builtin_prefetch(&out[l + 16], 1);
      }
      ++l;
    }
  }
  return a[0] + a[7] + side * 1e-300;
}

// A sense-reversing spin barrier for two: cheaper than OpenMP's here (1.3-1.5 us), so the
// bound stays generous.
struct SpinBarrier {
  alignas(64) std::atomic<int> count{0};
  alignas(64) std::atomic<long> generation{0};
  void wait() {
    const long g = generation.load(std::memory_order_acquire);
    if (count.fetch_add(1, std::memory_order_acq_rel) == 1) {
      count.store(0, std::memory_order_relaxed);
      generation.store(g + 1, std::memory_order_release);
    } else {
      while (generation.load(std::memory_order_acquire) == g) {
      }
    }
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "bench/logs";
  const double step_us = argc > 2 ? std::atof(argv[2]) : 280.0;
  const long pos_lines = argc > 3 ? std::atol(argv[3]) : 250;
  const long row_lines = argc > 4 ? std::atol(argv[4]) : 667;
  const int steps = argc > 5 ? std::atoi(argv[5]) : 3000;
  if (step_us < 10 || step_us > 1e5 || pos_lines < 0 || row_lines < 0 || pos_lines > 1000000 ||
      row_lines > 1000000 || steps < 10 || steps > 1000000) {
    std::fprintf(stderr, "bench_split: step us in [10, 1e5], lines in [0, 1e6], steps in [10, 1e6]\n");
    return 2;
  }
  if (bench::allowed_cpu_list().size() < 2) {
    std::fprintf(stderr, "bench_split: needs two processors\n");
    return 2;
  }
  bench::BenchLog log("bench_split",
                      fmt::format("a {:.0f} us step split on two processors; boundary {} position lines and {} "
                                  "row lines each way a step; {} steps",
                                  step_us, pos_lines, row_lines, steps));
  auto out = [&](const std::string& s) { log.out(s); };

  // Iterations that take step_us on the first processor.
  long iters = 100000;
  {
    const bench::PinnedTo pin(0);
    for (int round = 0; round < 20; ++round) {
      const auto t0 = std::chrono::steady_clock::now();
      double s = 0;
      for (int r = 0; r < 20; ++r) s += work(iters, nullptr, 0, nullptr, 0, r);
      volatile double sink = s;
      (void)sink;
      const double us = seconds_since(t0) / 20 * 1e6;
      if (std::abs(us / step_us - 1.0) < 0.02) break;
      iters = static_cast<long>(static_cast<double>(iters) * step_us / us);
    }
  }
  // Lines written by thread w in half-step h: [w][h]; h 0 rows (force), h 1 positions.
  std::vector<Line> buf[2][2];
  for (auto& w : buf) {
    w[0].assign(static_cast<std::size_t>(std::max(1L, row_lines)), Line{});
    w[1].assign(static_cast<std::size_t>(std::max(1L, pos_lines)), Line{});
  }
  // Reads and writes of half-step h: the force half reads positions and writes rows; the
  // integration half reads rows and writes positions.
  auto n_in = [&](int h, bool crossing) { return crossing ? (h == 0 ? pos_lines : row_lines) : 0L; };
  auto n_out = [&](int h, bool crossing) { return crossing ? (h == 0 ? row_lines : pos_lines) : 0L; };

  auto one_thread = [&](int cpu) {
    const bench::PinnedTo pin(cpu);
    const auto t0 = std::chrono::steady_clock::now();
    double s = 0;
    for (int k = 0; k < steps; ++k)
      for (int h = 0; h < 2; ++h)
        for (int w = 0; w < 2; ++w)  // both halves' work, in its own cache
          s += work(iters / 4, buf[1 - w][1 - h].data(), n_in(h, true), buf[w][h].data(), n_out(h, true), k);
    volatile double sink = s;
    (void)sink;
    return seconds_since(t0);
  };
  auto two_threads = [&](bool crossing) {
    SpinBarrier barrier;
    double elapsed = 0;
    auto body = [&](int me) {
      const bench::PinnedTo pin(me);
      barrier.wait();
      const auto t0 = std::chrono::steady_clock::now();
      double s = 0;
      for (int k = 0; k < steps; ++k)
        for (int h = 0; h < 2; ++h) {
          s += work(iters / 4, buf[1 - me][1 - h].data(), n_in(h, crossing), buf[me][h].data(), n_out(h, crossing), k);
          barrier.wait();
        }
      volatile double sink = s;
      (void)sink;
      if (me == 0) elapsed = seconds_since(t0);
    };
    std::thread other(body, 1);
    body(0);
    other.join();
    return elapsed;
  };

  out(fmt::format("{:>5} {:>10} {:>10} {:>12} {:>8} {:>14} {:>8}\n", "round", "1T cpu0 s", "1T cpu1 s",
                  "2T barriers", "ratio", "2T +boundary", "ratio"));
  double best_barriers = 0, best_boundary = 0;
  for (int round = 1; round <= 7; ++round) {  // alternated: the host's speed moves in minutes
    const double t0 = one_thread(0), t1 = one_thread(1);
    const double bare = two_threads(false), crossing = two_threads(true);
    const double one = std::min(t0, t1);
    best_barriers = std::max(best_barriers, one / bare);
    best_boundary = std::max(best_boundary, one / crossing);
    out(fmt::format("{:>5} {:>10.3f} {:>10.3f} {:>12.3f} {:>8.2f} {:>14.3f} {:>8.2f}\n", round, t0, t1, bare,
                    one / bare, crossing, one / crossing));
  }
  out(fmt::format("# best of the rounds: two threads / one {:.2f} with the barriers alone, {:.2f} with the "
                  "boundary too\n",
                  best_barriers, best_boundary));
  // This step's chains are latency-bound: they leave a shared core room for both threads, so
  // on one core's two hardware threads the ratio bounds the barriers and the boundary only.
  const std::string shared = log.shared_core_line();
  if (!shared.empty())
    out(shared + "# this program's step is latency-bound chains, which leave a shared core's pipes room for "
                 "both threads: its ratios above bound the barriers' and the boundary's cost, not the pipes'\n");
  log.write(dir, "split");
}
