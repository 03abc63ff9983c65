// Fit accuracy: recovery of known coefficients (both solvers), interval coverage under noise,
// autodiff against finite differences, identifiability of rho0.
#include <catch2/catch.hpp>

#include "fit/report.hpp"
#include "tests/fit/synthetic.hpp"

using namespace densa;
using namespace densa::fit;
using densa::fit::testing::synthetic_curve;
using densa::PathKind;

namespace {
laws::HarthongCoeffs<double> lead_truth() {
  auto k = laws::HarthongCoeffs<double>::from_m(4.17);
  k.rho0 = 0.6;  // inside the data, so that it is identifiable
  return k;
}
std::vector<double> as_vector(const laws::HarthongCoeffs<double>& k) {
  return {k.a1, k.a2, k.a3, k.b1, k.b2, k.rho0, k.p};
}
// Start 30 % away from the truth, alternating up and down (the density exponent p, held at its
// published 2 unless freed, stays).
std::vector<double> perturbed(std::vector<double> x) {
  for (std::size_t i = 0; i < x.size() && i < 6; ++i) x[i] *= (i % 2 ? 0.7 : 1.3);
  return x;
}
}  // namespace

TEST_CASE("Per-material fit recovers known coefficients to 4 digits, both solvers", "[fit]") {
  const auto truth = lead_truth();
  const std::vector<ReferenceCurve> curves{
      synthetic_curve(4.17, PathKind::isostatic, truth, 0.97, 40),
      synthetic_curve(4.17, PathKind::die, truth, 0.97, 40)};
  for (Solver s : {Solver::ceres, Solver::nlopt}) {
    FitOptions opt;
    opt.solver = s;
    opt.start = perturbed(as_vector(truth));
    const auto r = fit::fit(curves, opt);
    const auto t = as_vector(truth);
    for (std::size_t i = 0; i < t.size(); ++i) {
      INFO((s == Solver::ceres ? "ceres " : "nlopt ") << r.names[i] << " = " << r.x[i]
                                                      << ", truth " << t[i]);
      CHECK(log_relative_error(r.x[i], t[i]) >= 4.0);
    }
    CHECK(r.fitted_error[0].max < 1e-6);
  }
}

TEST_CASE("m-family fit recovers the ten constants and rho0 from curves of several m", "[fit]") {
  std::vector<double> truth = published_parameters(FitMode::m_family);
  truth[10] = 0.6;
  std::vector<ReferenceCurve> curves;
  for (double m : {2.0, 3.0, 5.0, 8.0})
    for (PathKind p : {PathKind::isostatic, PathKind::die})
      curves.push_back(synthetic_curve(m, p, coeffs_from_parameters<11>(truth.data(), m), 0.97, 30));
  for (Solver s : {Solver::ceres, Solver::nlopt}) {
    FitOptions opt;
    opt.mode = FitMode::m_family;
    opt.solver = s;
    opt.start = perturbed(truth);
    opt.global_evaluations = 2000;
    const auto r = fit::fit(curves, opt);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      INFO((s == Solver::ceres ? "ceres " : "nlopt ") << r.names[i] << " = " << r.x[i]
                                                      << ", truth " << truth[i]);
      CHECK(log_relative_error(r.x[i], truth[i]) >= 4.0);
    }
  }
}

TEST_CASE("Autodiff gradient of the objective matches central finite differences", "[fit]") {
  const auto truth = lead_truth();
  const std::vector<ReferenceCurve> curves{
      synthetic_curve(4.17, PathKind::isostatic, truth, 0.97, 30),
      synthetic_curve(4.17, PathKind::die, truth, 0.97, 30)};
  for (ResidualKind kind : {ResidualKind::log_ratio, ResidualKind::relative}) {
    FitOptions opt;
    opt.residual = kind;
    const auto x = perturbed(as_vector(truth));
    std::vector<double> grad;
    objective(curves, opt, x, &grad);
    REQUIRE(grad.size() == x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      auto xp = x, xm = x;
      const double h = 1e-6 * std::abs(x[i]);
      xp[i] += h;
      xm[i] -= h;
      const double fd = (objective(curves, opt, xp) - objective(curves, opt, xm)) / (2 * h);
      INFO("parameter " << i);
      CHECK(grad[i] == Approx(fd).epsilon(1e-5));
    }
  }
}

TEST_CASE("With 1 % noise the true coefficients fall inside the 95 % intervals", "[fit]") {
  // Pass rule: for every coefficient, the truth lies inside its interval in at least 16 of 20
  // seeded trials. With exact 95 % intervals the count is Binomial(20, 0.95), and P(<= 15) is
  // 1.6 %; intervals that ignore the residual scale or the t quantile miss far more often.
  // The noise is multiplicative log-normal, i.e. additive in the log residual.
  const auto truth = as_vector(lead_truth());
  std::vector<int> inside(truth.size(), 0);
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const std::vector<ReferenceCurve> curves{
        synthetic_curve(4.17, PathKind::isostatic, lead_truth(), 0.97, 40, 0.01, seed),
        synthetic_curve(4.17, PathKind::die, lead_truth(), 0.97, 40, 0.01, 1000 + seed)};
    FitOptions opt;
    const auto r = fit::fit(curves, opt);
    REQUIRE(r.notes.empty());
    CHECK(r.residual_sigma == Approx(0.01 / std::sqrt(40.0)).epsilon(0.35));
    for (std::size_t i = 0; i < truth.size(); ++i)
      if (r.ci_low[i] <= truth[i] && truth[i] <= r.ci_high[i]) ++inside[i];
  }
  // p, the density exponent, is held at its published 2 (no interval): the six others.
  for (std::size_t i = 0; i < 6; ++i) {
    INFO("coefficient " << parameter_names(FitMode::per_material)[i] << ": " << inside[i] << "/20");
    CHECK(inside[i] >= 16);
  }
}

TEST_CASE("rho0 is reported as not identifiable when every density is below it", "[fit]") {
  auto truth = lead_truth();
  truth.rho0 = 0.9;
  const std::vector<ReferenceCurve> curves{
      synthetic_curve(4.17, PathKind::isostatic, truth, 0.85, 30),
      synthetic_curve(4.17, PathKind::die, truth, 0.85, 30)};
  FitOptions opt;
  opt.start = as_vector(truth);
  (*opt.start)[5] = 0.88;
  const auto r = fit::fit(curves, opt);
  // Below rho0 the density term is off, so neither rho0 nor its prefactor a3 is seen.
  for (int i : {2, 5}) {
    CHECK_FALSE(r.identifiable[i]);
    CHECK(std::isnan(r.std_error[i]));
  }
  std::string notes;
  for (const auto& n : r.notes) notes += n + "\n";
  CHECK_THAT(notes, Catch::Contains("rho0 is not identifiable: every reference density is below it"));
  for (int i : {0, 1, 3, 4}) {
    CHECK(r.identifiable[i]);
    CHECK(std::isfinite(r.std_error[i]));
  }
}

TEST_CASE("Fit rejects inconsistent input", "[fit]") {
  const auto truth = lead_truth();
  std::vector<ReferenceCurve> curves{synthetic_curve(4.17, PathKind::isostatic, truth, 0.9, 10),
                                     synthetic_curve(3.0, PathKind::isostatic, truth, 0.9, 10)};
  CHECK_THROWS_WITH(fit::fit(curves, {}), Catch::Contains("per-material fit needs curves of one material"));
  FitOptions opt;
  opt.fixed = {"a9"};
  CHECK_THROWS_WITH(fit::fit({curves[0]}, opt), Catch::Contains("unknown parameter 'a9'"));
  opt.fixed = {};
  opt.start = std::vector<double>{1, 2, 3};
  CHECK_THROWS_WITH(fit::fit({curves[0]}, opt), Catch::Contains("3 values for 7 parameters"));
  CHECK_THROWS_AS(fit::fit({}, {}), InputError);
}

TEST_CASE("Ceres multistart ignores random starts the law cannot evaluate", "[fit]") {
  // Random starts inside the bounds can make the stress non-positive, where the log residual is
  // undefined: Ceres then fails with cost -1, which must never be taken as the best run.
  const auto truth = lead_truth();
  const std::vector<ReferenceCurve> curves{
      synthetic_curve(4.17, PathKind::isostatic, truth, 0.97, 30),
      synthetic_curve(4.17, PathKind::die, truth, 0.97, 30)};
  FitOptions opt;
  opt.multistart = 12;
  opt.seed = 3;
  // Bounds that let a1 and a2 go negative make many random starts fail.
  opt.lower = std::vector<double>{-10, -50, 0, 1e-3, 1e-3, 0.3, 0.3};
  const auto r = fit::fit(curves, opt);
  CHECK(r.runs[0].cost >= 0.0);
  CHECK(r.n_residuals == 60);
  CHECK(r.fitted_error[0].rms < 1e-4);
}

TEST_CASE("The lateral stress of die curves is fitted when weighted, and always reported", "[fit]") {
  const auto truth = lead_truth();
  // BCC die: the diagonal contacts load the lateral faces, so the unit cell has a lateral
  // stress. The axial data are corrupted by 30 %, the lateral data exact.
  auto curve = synthetic_curve(4.17, PathKind::die, truth, 0.78, 25, 0.0, 0, unitcell::Lattice::bcc);
  REQUIRE(curve.sxx.back() > 0.0);
  for (double& s : curve.szz) s *= 1.3;
  FitOptions opt;
  opt.fixed = {"b1", "b2", "rho0"};
  auto start = as_vector(truth);
  for (int i = 0; i < 3; ++i) start[i] *= 1.2;
  opt.start = start;
  // Lateral only: the exact lateral data give back a1, a2, a3.
  opt.axial_weight = 0.0;
  opt.lateral_weight = 1.0;
  const auto lat = fit::fit({curve}, opt);
  const auto t = as_vector(truth);
  for (int i = 0; i < 3; ++i) {
    INFO(lat.names[i] << " = " << lat.x[i] << ", truth " << t[i]);
    CHECK(log_relative_error(lat.x[i], t[i]) >= 4.0);
  }
  REQUIRE(lat.fitted_error[0].lateral.count > 10);
  CHECK(lat.fitted_error[0].lateral.rms < 1e-6);
  // Axial only, on the corrupted data: far from the truth, so it is the lateral column above
  // that carried the information.
  opt.axial_weight = 1.0;
  opt.lateral_weight = 0.0;
  const auto ax = fit::fit({curve}, opt);
  double worst = 15.0;
  for (int i = 0; i < 3; ++i) worst = std::min(worst, log_relative_error(ax.x[i], t[i]));
  CHECK(worst < 2.0);
  CHECK(ax.fitted_error[0].lateral.rms > 1e-3);  // reported although not fitted
}

TEST_CASE("A cell without lateral stress reports it fully off and refuses a log lateral fit", "[fit]") {
  const auto truth = lead_truth();
  auto curve = synthetic_curve(4.17, PathKind::die, truth, 0.9, 20);
  // A reference lateral stress (half the axial, as an FE cell gives near rho 0.8) on the SC die
  // cell, whose pairwise law gives none.
  for (std::size_t i = 0; i < curve.szz.size(); ++i) curve.sxx[i] = curve.syy[i] = 0.5 * curve.szz[i];
  FitOptions opt;
  opt.fixed = {"a1", "a2", "a3", "b1", "b2", "rho0"};
  opt.start = as_vector(truth);
  const auto r = fit::fit({curve}, opt);
  CHECK(r.fitted_error[0].lateral.count > 10);
  CHECK(r.fitted_error[0].lateral.rms == Approx(1.0));
  CHECK_THAT(summary_text(r, opt, {curve}), Catch::Contains("the unit cell carries no lateral stress"));
  opt.lateral_weight = 1.0;
  CHECK_THROWS_WITH(fit::fit({curve}, opt), Catch::Contains("gives no lateral stress") &&
                                                Catch::Contains("--residual relative"));
}
