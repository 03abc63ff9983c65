#pragma once
// What every benchmark program shares: lines printed and kept for the dated log file.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <sched.h>
#include <string>
#include <thread>
#include <utility>
#include <vector>
#include <unistd.h>

#include "dem/io/provenance.hpp"

namespace densa::bench {

// The processors the calling thread may use (its affinity mask), in order; empty if unknown.
inline std::vector<int> allowed_cpu_list() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

// Pins the calling thread to the k-th processor it may use (k taken modulo their count) while
// it lives, and restores its mask after; k < 0 pins nothing.
class PinnedTo {
 public:
  explicit PinnedTo(int k) {
    const std::vector<int> cpus = allowed_cpu_list();
    if (k < 0 || cpus.empty() || sched_getaffinity(0, sizeof old_, &old_) != 0) return;
    cpu_ = cpus[static_cast<std::size_t>(k) % cpus.size()];
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu_, &one);
    pinned_ = sched_setaffinity(0, sizeof one, &one) == 0;
  }
  bool pinned() const { return pinned_; }
  int cpu() const { return cpu_; }
  PinnedTo(const PinnedTo&) = delete;
  PinnedTo& operator=(const PinnedTo&) = delete;
  ~PinnedTo() {
    if (pinned_) sched_setaffinity(0, sizeof old_, &old_);
  }

 private:
  cpu_set_t old_{};
  int cpu_ = -1;
  bool pinned_ = false;
};

class BenchLog {
 public:
  // Prints the header "# <program>, densa <version>, <date>; <scene>".
  BenchLog(std::string program, const std::string& scene) : program_(std::move(program)) {
    char buf[32];
    const std::time_t t = std::time(nullptr);
    std::strftime(buf, sizeof buf, "%Y-%m-%d", std::gmtime(&t));
    date_ = buf;
    out(fmt::format("# {}, densa {}, {}; {}\n", program_, io::version_string(), date_, scene));
    out(fmt::format("# processors its main thread may use: {}; the engine's threads (its team) are not bound to "
                    "processors\n",
                    allowed_cpus()));
    processor_speeds("start");
  }
  // One line: how long a fixed loop takes pinned to each processor the run may use, against
  // the fastest. This machine's processors are virtual and at times differ by a third (the
  // host's load): two-thread ratios read beside it. Called at the start and at the end.
  void processor_speeds(const char* when) {
    std::vector<std::pair<int, double>> ms;
    const int count = static_cast<int>(allowed_cpu_list().size());
    for (int which = 0; which < count; ++which) {
      const PinnedTo pin(which);
      if (!pin.pinned()) continue;
      std::vector<double> reps;
      for (int rep = 0; rep < 5; ++rep) {  // the median of five: a preemption is not the processor
        const auto t0 = std::chrono::steady_clock::now();
        volatile double sink = 0.0;
        double a = 1.0;
        for (int k = 0; k < 2000000; ++k) a = a * 0.9999999 + 1e-7;  // a dependent chain
        sink = a;
        (void)sink;
        reps.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
      std::sort(reps.begin(), reps.end());
      ms.emplace_back(pin.cpu(), reps[2]);
    }
    if (ms.empty()) return;
    double fastest = 1e30;
    for (const auto& [c, t] : ms) fastest = std::min(fastest, t);
    std::string line = fmt::format("# processor speeds at the {} (a fixed loop pinned to each, median of five, fastest = 1):", when);
    for (const auto& [c, t] : ms) line += fmt::format(" cpu{} {:.2f}", c, fastest / t);
    out(line + "\n");
    processors_busy(when, count);
    line_hand_over(when, count);
  }
  // One line: a cache line handed back and forth between the first two processors (one writes,
  // the other waits to see it and writes back), the median of five rounds of 1e5 hand-overs.
  // A two-thread step hands rows and positions between the cores; this time has read 230-250
  // ns one way on this VM (a core of another chiplet's, or of another socket's, distance).
  void line_hand_over(const char* when, int count) {
    if (count < 2) return;
    constexpr long kTrips = 100000;
    std::vector<double> ns;
    for (int round = 0; round < 5; ++round) {
      alignas(64) std::atomic<long> line{0};
      std::thread other([&] {
        const PinnedTo pin(1);
        for (long k = 1; k < 2 * kTrips; k += 2) {
          while (line.load(std::memory_order_acquire) != k) {
          }
          line.store(k + 1, std::memory_order_release);
        }
      });
      const PinnedTo pin(0);
      const auto t0 = std::chrono::steady_clock::now();
      for (long k = 0; k < 2 * kTrips; k += 2) {
        while (line.load(std::memory_order_acquire) != k) {
        }
        line.store(k + 1, std::memory_order_release);
      }
      other.join();
      ns.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                   (2.0 * kTrips));
    }
    std::sort(ns.begin(), ns.end());
    const std::vector<int> cpus = allowed_cpu_list();  // PinnedTo(k) took the k-th of these
    out(fmt::format("# a cache line handed between cpu{} and cpu{} at the {}: {:.0f} ns one way (median of "
                    "five rounds of 1e5; {:.0f}-{:.0f})\n",
                    cpus[0], cpus[1], when, ns[2], ns[0], ns[4]));
  }
  // Two lines: loops of independent chains on each processor alone, then on all at once,
  // against the fastest alone.
  // - Scalar chains, bound by one chain's latency times its share of the processor: the
  //   dependent chain above does not show a host that shares a processor's time with other
  //   work; such a processor has read 0.55-0.65 in this loop while the chain read 0.97-1.00.
  // - Chains in SIMD lanes, enough to fill the core's floating-point pipes: two processors
  //   that are one core's two hardware threads (SMT siblings) share those pipes and read
  //   about 0.5 each at once, where the scalar loop leaves room for both and reads 1.00 (an
  //   AMD EPYC VM of 2026-12-24: 0.45-0.53 against 0.99-1.00). On such a host two
  //   threads of the engine cannot pass what two copies at once reach.
  void processors_busy(const char* when, int count) {
    if (count < 2) return;
    busy_line(when, count, "independent chains", &independent_chains);
    const double at_once = busy_line(when, count, "chains in SIMD lanes (the floating-point pipes full)", &simd_chains);
    pipes_at_once_ = std::min(pipes_at_once_, at_once);
  }
  // A line when some processor's SIMD chains ran at most 0.75 of the fastest alone with every
  // processor busy, at the start or the end so far: the processors share a core's pipes.
  std::string shared_core_line() const {
    if (pipes_at_once_ > 0.75) return "";
    return fmt::format("# the processors share one core's floating-point pipes (chains in SIMD lanes read {:.2f} "
                       "with all busy at once): they are one core's hardware threads, and two threads of a run "
                       "whose arithmetic fills the pipes cannot pass what two copies at once reach\n",
                       pipes_at_once_);
  }
  // Returns the slowest processor's at-once speed.
  double busy_line(const char* when, int count, const char* what, void (*loop)()) {
    // The mean of ten, not the median: a host that takes the processor for some milliseconds
    // at a time slows a run by its share, which one short loop can miss.
    auto run = [loop](double& ms) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int rep = 0; rep < 10; ++rep) loop();
      ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 10;
    };
    std::vector<double> alone(count), busy(count);
    for (int which = 0; which < count; ++which) {
      const PinnedTo pin(which);
      run(alone[which]);
    }
    std::vector<std::thread> threads;
    for (int which = 0; which < count; ++which)
      threads.emplace_back([&, which] {
        const PinnedTo pin(which);
        run(busy[which]);
      });
    for (auto& t : threads) t.join();
    const double fastest = *std::min_element(alone.begin(), alone.end());
    const std::vector<int> cpus = allowed_cpu_list();
    auto cpu = [&](int which) { return cpus[static_cast<std::size_t>(which) % cpus.size()]; };
    auto speeds = [&](const std::vector<double>& ms) {
      std::string s;
      for (int which = 0; which < count; ++which) s += fmt::format(" cpu{} {:.2f}", cpu(which), fastest / ms[which]);
      return s;
    };
    out(fmt::format("# {} at the {} (mean of ten, the fastest alone = 1): alone{}; all busy at once{}\n", what, when,
                    speeds(alone), speeds(busy)));
    return fastest / *std::max_element(busy.begin(), busy.end());
  }
  // 16 scalar chains, about 16 ms on this machine's faster processor (scalar: the host's
  // sharing showed in them, and not in the same loop in SIMD lanes over 2 ms).
  [[gnu::optimize("no-tree-vectorize")]] static void independent_chains() {
    double a[16];
    for (int q = 0; q < 16; ++q) a[q] = 1.0 + q;
    for (int k = 0; k < 3000000; ++k)
      for (double& x : a) x = x * 0.9999999 + 1e-7;
    volatile double sink = a[0] + a[15];
    (void)sink;
  }
  // 24 chains of two lanes (the engine's build: SSE2, a multiply and an add a step), about 13 ms
  // alone: more chains than the pipes' latency hides, so the pipes, not a chain, set the time.
  static void simd_chains() {
    typedef double Lanes __attribute__((vector_size(16)));
    Lanes a[24];
    for (int q = 0; q < 24; ++q) a[q] = Lanes{1.0 + q, 2.0 + q};
    const Lanes mul{0.9999999, 0.9999999}, add{1e-7, 1e-7};
    for (int k = 0; k < 2000000; ++k)
      for (Lanes& x : a) x = x * mul + add;
    volatile double sink = a[0][0] + a[23][1];
    (void)sink;
  }
  void out(const std::string& s) {
    std::fputs(s.c_str(), stdout);
    std::fflush(stdout);
    text_ += s;
  }
  const std::string& date() const { return date_; }
  // Writes <dir>/<stem>-<date>.txt and returns its path.
  std::string write(const std::string& dir, const std::string& stem) {
    processor_speeds("end");
    // A log of the same bench and day is kept: this one is <stem>-<date>-2.txt, -3, ...
    std::string file = fmt::format("{}/{}-{}.txt", dir, stem, date_);
    for (int k = 2; std::filesystem::exists(file); ++k) file = fmt::format("{}/{}-{}-{}.txt", dir, stem, date_, k);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) {  // the folder's own reason, not only that the file could not be written
      std::fprintf(stderr, "%s: cannot create %s: %s\n", program_.c_str(), dir.c_str(), ec.message().c_str());
      std::exit(1);
    }
    std::ofstream f(file);
    f << text_;
    f.close();
    if (!f) {  // a log said written that was not: a run's figures lost without a word
      std::fprintf(stderr, "%s: cannot write %s\n", program_.c_str(), file.c_str());
      std::exit(1);
    }
    std::printf("written %s\n", file.c_str());
    return file;
  }

 private:
  // "0,1 of 2", from the affinity mask: a run pinned with taskset says so in its log.
  static std::string allowed_cpus() {
    const std::vector<int> cpus = allowed_cpu_list();
    if (cpus.empty()) return "unknown";
    std::string list;
    for (int c : cpus) {
      if (!list.empty()) list += ',';
      list += std::to_string(c);
    }
    return fmt::format("{} of {}", list, sysconf(_SC_NPROCESSORS_ONLN));
  }
  std::string program_, date_, text_;
  double pipes_at_once_ = 1.0;  // the lowest at-once speed of the SIMD chains so far
};

}  // namespace densa::bench
