// Benchmark: wall time and evaluations of the fits on the shipped FE datasets: per material
// (lead, copper), Ceres against NLopt on the same problem, and the m-family fit over all
// shipped curves. Writes bench/logs/fit-DATE.txt. Usage: bench_fit [log folder] [datasets]
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "bench/bench_log.hpp"
#include "fit/fit.hpp"

using namespace densa;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "bench/logs";
  const std::string data = argc > 2 ? argv[2] : "datasets/fe";
  bench::BenchLog log("bench_fit", "one thread, seed 1");
  auto out = [&](const std::string& s) { log.out(s); };
  out(fmt::format("{:<28} {:<40} {:>10} {:>12} {:>12} {:>10}\n", "problem", "solver", "wall_s",
                  "curve_evals", "cost", "best_max_rms"));
  auto report = [&](const std::string& name, const fit::FitResult& r) {
    double worst = 0;
    for (const auto& e : r.fitted_error) worst = std::max(worst, e.rms);
    for (const auto& run : r.runs)
      out(fmt::format("{:<28} {:<40} {:>10.3f} {:>12} {:>12.4e} {:>10.4f}\n", name, run.solver,
                      run.wall_seconds, run.evaluations, run.cost, worst));
  };
  for (const char* m : {"lead", "copper"}) {
    std::vector<fit::ReferenceCurve> curves;
    for (const char* p : {"isostatic", "die"})
      curves.push_back(fit::read_reference_curve(fmt::format("{}/{}_sc_{}.csv", data, m, p)));
    for (int starts : {1, 4}) {
      fit::FitOptions o;
      o.solver = starts == 1 ? fit::Solver::both : fit::Solver::ceres;
      o.multistart = starts;
      report(fmt::format("{} per-material ms={}", m, starts), fit::fit(curves, o));
    }
  }
  std::vector<fit::ReferenceCurve> all;
  for (const auto& e : fs::directory_iterator(data))
    if (e.path().extension() == ".csv") all.push_back(fit::read_reference_curve(e.path().string()));
  fit::FitOptions o;
  o.mode = fit::FitMode::m_family;
  o.solver = fit::Solver::both;
  report(fmt::format("m-family ({} curves)", all.size()), fit::fit(all, o));
  log.write(dir, "fit");
}
