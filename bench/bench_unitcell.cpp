// Benchmark: wall time of one full unit-cell curve (200 points), per law, lattice and path,
// in double and with 6-component Jets (what a Ceres fit evaluates), and the accuracy bought by
// the quadrature tolerance. Prints a table and writes it to bench/logs/ (argument 1: folder).
#include <algorithm>
#include <ceres/jet.h>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fmt/format.h>
#include <fstream>
#include <string>
#include <vector>

#include "bench/bench_log.hpp"
#include "unitcell/unit_cell.hpp"

using namespace densa;
using namespace densa::unitcell;

namespace {
const Material lead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "datasets/materials.toml"};

template <class F>
double median_us(F&& f, int reps) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

StrainPath path_for(Lattice lat, PathKind k, int points = 200) {
  return monotone_path(k, lattice_info(lat).touching_density(), 0.95, points);
}
}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "bench/logs";
  bench::BenchLog log("bench_unitcell",
                      "one curve = 200 points to rho 0.95, lead; median of repeated runs, one thread");
  auto out = [&](const std::string& s) { log.out(s); };
  out(fmt::format("{:<10} {:<4} {:<10} {:>12} {:>12} {:>10}\n", "law", "lat", "path", "double_us",
                  "jet6_us", "S_evals"));
  for (auto law : {laws::kind_of<laws::Hertz>, laws::kind_of<laws::Storakers>, laws::kind_of<laws::Harthong>})
    for (Lattice lat : {Lattice::sc, Lattice::bcc, Lattice::fcc})
      for (PathKind pk : {PathKind::isostatic, PathKind::die}) {
        UnitCellOptions opt;
        opt.lattice = lat;
        LawOptions lo;
        lo.kind = law;
        const auto path = path_for(lat, pk);
        const auto model = make_law_model(lo, lead);
        long evals = 0;
        const double td = median_us([&] { evals = compact<double>(opt, path, model).evaluations; }, 51);
        using Jet = ceres::Jet<double, 6>;
        auto c = lo.harthong_coeffs(lead);
        laws::HarthongCoeffs<Jet> cj{Jet(c.a1, 0), Jet(c.a2, 1), Jet(c.a3, 2),
                                     Jet(c.b1, 3), Jet(c.b2, 4), Jet(c.rho0, 5)};
        const auto model_j = make_law_model<Jet>(lo, lead, cj);
        const double tj = median_us([&] { compact<Jet>(opt, path, model_j); }, 21);
        out(fmt::format("{:<10} {:<4} {:<10} {:>12.1f} {:>12.1f} {:>10}\n",
                        laws::law_info(law).name, lattice_info(lat).name, path.name, td, tj, evals));
      }

  // Accuracy against cost: the Harthong SC curve at rho 0.95 with few output points (long
  // intervals) and a loose or tight quadrature tolerance, against a 1e-13 reference.
  out("\n# Harthong, SC: output points and quadrature tolerance against the relative error of "
      "szz at rho 0.95\n");
  out(fmt::format("{:<10} {:>7} {:<8} {:>14} {:>12} {:>10}\n", "path", "points", "rel_tol",
                  "rel_err_0.95", "double_us", "S_evals"));
  for (PathKind pk : {PathKind::isostatic, PathKind::die}) {
    UnitCellOptions ref_opt;
    ref_opt.rel_tol = 1e-13;
    LawOptions lo;
    const auto model = make_law_model(lo, lead);
    const double ref = compact<double>(ref_opt, path_for(Lattice::sc, pk), model).points.back().stress[2];
    for (int points : {1, 5, 20, 200})
      for (double tol : {1e-3, 1e-6, 1e-10}) {
        UnitCellOptions opt;
        opt.rel_tol = tol;
        const auto path = path_for(Lattice::sc, pk, points);
        UnitCellCurve<double> c;
        const double t = median_us([&] { c = compact<double>(opt, path, model); }, 51);
        out(fmt::format("{:<10} {:>7} {:<8.0e} {:>14.3e} {:>12.1f} {:>10}\n", path.name, points, tol,
                        std::abs(c.points.back().stress[2] / ref - 1.0), t, c.evaluations));
      }
  }
  log.write(dir, "unitcell");
  return 0;
}
