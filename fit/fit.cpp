#include "fit/fit.hpp"

#include <ceres/ceres.h>
#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <gsl/gsl_cdf.h>
#include <map>
#include <memory>
#include <nlopt.hpp>
#include <random>

#include "dem/common/error.hpp"
#include "dem/common/law_model.hpp"
#include "unitcell/unit_cell.hpp"

namespace densa::fit {
namespace {

// A reference curve made ready for the unit cell: the path through its fitted densities.
struct Prepared {
  const ReferenceCurve* curve;
  std::vector<int> used;  // indices of the curve's points on the path (axial stress above floor)
  unitcell::StrainPath path;
  unitcell::UnitCellOptions cell;
  double weight;          // w_c: axial residual multiplier (0: no axial residuals)
  std::vector<int> lateral;  // positions j in `used` whose lateral stress is fitted
  double lateral_weight = 0.0;
  std::shared_ptr<unitcell::FreeRadiusCache> radii = std::make_shared<unitcell::FreeRadiusCache>();
  std::size_t residual_count() const { return (weight > 0 ? used.size() : 0) + lateral.size(); }
};

// The lateral stress of point i of a die curve that carries one, else 0 (not fitted).
double lateral_reference(const ReferenceCurve& c, std::size_t i) {
  return c.path == PathKind::die && !c.sxx.empty() ? c.lateral(i) : 0.0;
}

Prepared prepare(const ReferenceCurve& c, const FitOptions& opt, bool all_points = false) {
  Prepared p{&c, {}, {}, {}, 1.0, {}, 0.0, std::make_shared<unitcell::FreeRadiusCache>()};
  p.cell.lattice = c.lattice;
  p.cell.rel_tol = 1e-10;
  p.cell.volume_conserving = opt.volume_conserving;
  p.cell.surface_fraction = opt.surface_fraction;
  const double rho_start = unitcell::lattice_info(c.lattice).touching_density();
  double smax = 0.0;
  for (double s : c.szz) smax = std::max(smax, s);
  for (std::size_t i = 0; i < c.rho.size(); ++i)
    if (c.rho[i] > rho_start * (1 + 1e-9) && c.rho[i] >= opt.rho_min && c.rho[i] <= opt.rho_max &&
        (all_points || c.szz[i] > opt.stress_floor * smax) &&
        c.szz[i] > 0.0)
      p.used.push_back(static_cast<int>(i));
  if (p.used.empty())
    throw InputError(fmt::format("{}: no point above the touching density {:.4f} with a stress "
                                 "above {} of the maximum",
                                 c.file, rho_start, opt.stress_floor));
  std::vector<double> densities;
  for (int i : p.used) densities.push_back(c.rho[i]);
  p.path = unitcell::path_through_densities(
      std::string(path_name(c.path)), path_direction(c.path), rho_start, densities);
  p.weight = std::sqrt(opt.axial_weight * c.weight / static_cast<double>(p.used.size()));
  if (opt.lateral_weight > 0.0) {
    double lmax = 0.0;
    for (int i : p.used) lmax = std::max(lmax, lateral_reference(c, i));
    for (std::size_t j = 0; j < p.used.size(); ++j) {
      const double l = lateral_reference(c, p.used[j]);
      if (l > 0.0 && l > opt.stress_floor * lmax) p.lateral.push_back(static_cast<int>(j));
    }
    if (!p.lateral.empty())
      p.lateral_weight = std::sqrt(opt.lateral_weight * c.weight / static_cast<double>(p.lateral.size()));
  }
  if (p.residual_count() == 0)
    throw InputError(fmt::format("{}: no residual left (axial weight 0 and no lateral data)", c.file));
  return p;
}

// The law the fit refits, mixed like every other use of it.
LawOptions harthong_options(const FitOptions& opt) {
  LawOptions o;
  o.kind = laws::kind_of<laws::Harthong>;
  o.h_convention = opt.h_convention;
  o.rho_cap = opt.rho_cap;
  o.volume_conserving = opt.volume_conserving;
  o.surface_fraction = opt.surface_fraction;
  return o;
}

// The unit cell's axial stress szz and lateral stress (sxx + syy)/2 at the curve's densities.
template <class T>
struct Predicted {
  std::vector<T> axial, lateral;
};
template <class T>
Predicted<T> predicted_stresses(const Prepared& p, const laws::HarthongCoeffs<T>& k,
                                const FitOptions& opt) {
  const auto out = unitcell::compact<T>(p.cell, p.path,
                                        make_law_model<T>(harthong_options(opt), p.curve->material, k),
                                        p.radii.get());
  Predicted<T> s;
  s.axial.reserve(p.used.size());
  s.lateral.reserve(p.used.size());
  for (std::size_t j = 0; j < p.used.size(); ++j) {
    const auto& st = out.points[j + 1].stress;
    s.axial.push_back(st[2]);
    s.lateral.push_back(T(0.5) * (st[0] + st[1]));
  }
  return s;
}
template <class T>
std::vector<T> predicted_stress(const Prepared& p, const laws::HarthongCoeffs<T>& k,
                                const FitOptions& opt) {
  return predicted_stresses<T>(p, k, opt).axial;
}

// The residual block of one curve (P parameters), for Ceres autodiff and NLopt in double.
template <int P>
struct CurveCost {
  const Prepared* p;
  const FitOptions* opt;
  long* evaluations;

  template <class T>
  bool operator()(const T* x, T* r) const {
    using std::log;
    ++*evaluations;
    const auto k = coeffs_from_parameters<P>(x, p->curve->material.m);
    Predicted<T> s;
    try {
      s = predicted_stresses<T>(*p, k, *opt);
    } catch (const SimulationError&) {
      return false;
    }
    auto residual = [&](const T& pred, double ref, double w, T& out) {
      if (opt->residual == ResidualKind::log_ratio) {
        if (!(laws::scalar_of(pred) > 0.0)) return false;
        out = T(w) * log(pred / T(ref));
      } else {
        out = T(w) * (pred / T(ref) - T(1.0));
      }
      return true;
    };
    std::size_t n = 0;
    if (p->weight > 0)
      for (std::size_t j = 0; j < s.axial.size(); ++j)
        if (!residual(s.axial[j], p->curve->szz[p->used[j]], p->weight, r[n++])) return false;
    for (int j : p->lateral)
      if (!residual(s.lateral[j], lateral_reference(*p->curve, p->used[j]), p->lateral_weight, r[n++]))
        return false;
    return true;
  }
};

template <int P>
ceres::CostFunction* make_cost(const Prepared& p, const FitOptions& opt, long* evaluations) {
  return new ceres::AutoDiffCostFunction<CurveCost<P>, ceres::DYNAMIC, P>(
      new CurveCost<P>{&p, &opt, evaluations}, static_cast<int>(p.residual_count()));
}

// Residuals of one curve in double, whatever the parameter count.
bool residuals(const Prepared& p, const FitOptions& opt, const double* x, double* r, long* ev) {
  return x && (opt.mode == FitMode::per_material ? CurveCost<7>{&p, &opt, ev}(x, r)
                                                 : CurveCost<11>{&p, &opt, ev}(x, r));
}

ceres::LossFunction* make_loss(const FitOptions& o) {
  switch (o.loss) {
    case Loss::huber:
      return new ceres::HuberLoss(o.loss_scale);
    case Loss::cauchy:
      return new ceres::CauchyLoss(o.loss_scale);
    case Loss::none:
      break;
  }
  return nullptr;
}

// One Ceres problem over the prepared curves with x as its single parameter block.
struct CeresProblem {
  std::vector<double> x;
  std::unique_ptr<ceres::Problem> problem;
  long evaluations = 0;

  CeresProblem(const std::vector<Prepared>& prep, const FitOptions& opt, std::vector<double> x0,
               const std::vector<double>& lo, const std::vector<double>& hi,
               const std::vector<int>& constant)
      : x(std::move(x0)), problem(std::make_unique<ceres::Problem>()) {
    const int n = static_cast<int>(x.size());
    for (const auto& p : prep)
      problem->AddResidualBlock(n == 7 ? make_cost<7>(p, opt, &evaluations)
                                       : make_cost<11>(p, opt, &evaluations),
                                make_loss(opt), x.data());
    for (int i = 0; i < n; ++i) {
      problem->SetParameterLowerBound(x.data(), i, lo[i]);
      problem->SetParameterUpperBound(x.data(), i, hi[i]);
    }
    if (static_cast<int>(constant.size()) == n) {
      problem->SetParameterBlockConstant(x.data());
    } else if (!constant.empty()) {
      problem->SetManifold(x.data(), new ceres::SubsetManifold(n, constant));
    }
  }
};

SolverRun run_ceres(const std::vector<Prepared>& prep, const FitOptions& opt,
                    const std::vector<double>& x0, const std::vector<double>& lo,
                    const std::vector<double>& hi, const std::vector<int>& constant) {
  const auto t0 = std::chrono::steady_clock::now();
  std::mt19937_64 rng(opt.seed);
  SolverRun best{"ceres (Levenberg-Marquardt, autodiff)", x0, INFINITY, 0, 0.0, "", false};
  for (int s = 0; s < opt.multistart; ++s) {
    std::vector<double> start = x0;
    if (s > 0)
      for (std::size_t i = 0; i < start.size(); ++i)
        if (std::find(constant.begin(), constant.end(), static_cast<int>(i)) == constant.end())
          start[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
    CeresProblem cp(prep, opt, start, lo, hi, constant);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 500;
    so.function_tolerance = 1e-16;
    so.parameter_tolerance = 1e-14;
    so.gradient_tolerance = 1e-20;
    so.num_threads = 1;
    ceres::Solver::Summary sum;
    ceres::Solve(so, cp.problem.get(), &sum);
    best.evaluations += cp.evaluations;
    // A start where the law cannot be evaluated (a random start can give negative stresses)
    // ends in FAILURE with cost -1: it never wins.
    if (sum.termination_type == ceres::FAILURE || !(sum.final_cost >= 0.0)) continue;
    if (sum.final_cost < best.cost) {
      best.x = cp.x;
      best.cost = sum.final_cost;
      best.termination = sum.message;
      best.converged = sum.termination_type == ceres::CONVERGENCE;
    }
  }
  best.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!std::isfinite(best.cost))
    throw SimulationError("fit: every Ceres start failed to evaluate the unit cell (check the "
                          "start values and bounds)");
  return best;
}

struct NloptData {
  const std::vector<Prepared>* prep;
  const FitOptions* opt;
  std::vector<double> full;  // the full parameter vector; free entries overwritten
  std::vector<int> free;
  std::unique_ptr<ceres::LossFunction> loss;
  long evaluations = 0;
};

double nlopt_objective(unsigned n, const double* xf, double* grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  (void)grad;  // derivative-free algorithms only
  for (unsigned i = 0; i < n; ++i) d->full[d->free[i]] = xf[i];
  double cost = 0.0;
  for (const auto& p : *d->prep) {
    std::vector<double> r(p.residual_count());
    if (!residuals(p, *d->opt, d->full.data(), r.data(), &d->evaluations)) return 1e30;
    for (double ri : r) {
      double rho[3] = {ri * ri, 1.0, 0.0};
      if (d->loss) d->loss->Evaluate(ri * ri, rho);
      cost += 0.5 * rho[0];
    }
  }
  return std::isfinite(cost) ? cost : 1e30;
}

SolverRun run_nlopt(const std::vector<Prepared>& prep, const FitOptions& opt,
                    const std::vector<double>& x0, const std::vector<double>& lo,
                    const std::vector<double>& hi, const std::vector<int>& constant) {
  const auto t0 = std::chrono::steady_clock::now();
  NloptData d{&prep, &opt, x0, {}, std::unique_ptr<ceres::LossFunction>(make_loss(opt)), 0};
  for (int i = 0; i < static_cast<int>(x0.size()); ++i)
    if (std::find(constant.begin(), constant.end(), i) == constant.end()) d.free.push_back(i);
  const unsigned n = static_cast<unsigned>(d.free.size());
  std::vector<double> xf(n), lf(n), hf(n);
  for (unsigned i = 0; i < n; ++i) {
    xf[i] = x0[d.free[i]];
    lf[i] = lo[d.free[i]];
    hf[i] = hi[d.free[i]];
  }
  nlopt::srand(opt.seed);
  const nlopt::algorithm ga = opt.global == GlobalAlgorithm::crs2    ? nlopt::GN_CRS2_LM
                              : opt.global == GlobalAlgorithm::isres ? nlopt::GN_ISRES
                                                                     : nlopt::GN_DIRECT_L;
  const char* gname = opt.global == GlobalAlgorithm::crs2    ? "crs2"
                      : opt.global == GlobalAlgorithm::isres ? "isres"
                                                             : "direct-l";
  SolverRun run{fmt::format("nlopt ({} global + bobyqa polish)", gname), x0, 0, 0, 0, "", false};
  double f = 0.0;
  std::string msg;
  if (n > 0) {
    try {
      nlopt::opt g(ga, n);
      g.set_lower_bounds(lf);
      g.set_upper_bounds(hf);
      g.set_min_objective(nlopt_objective, &d);
      g.set_maxeval(opt.global_evaluations);
      g.optimize(xf, f);
    } catch (const nlopt::roundoff_limited&) {
    } catch (const std::exception& e) {
      msg += fmt::format("global stage: {}; ", e.what());
    }
    try {
      nlopt::opt l(nlopt::LN_BOBYQA, n);
      l.set_lower_bounds(lf);
      l.set_upper_bounds(hf);
      l.set_min_objective(nlopt_objective, &d);
      l.set_xtol_rel(1e-13);
      l.set_ftol_rel(1e-16);
      l.set_maxeval(opt.local_evaluations);
      const auto res = l.optimize(xf, f);
      run.converged = res == nlopt::XTOL_REACHED || res == nlopt::FTOL_REACHED ||
                      res == nlopt::SUCCESS;
      msg += fmt::format("bobyqa result code {}", static_cast<int>(res));
    } catch (const nlopt::roundoff_limited&) {
      run.converged = true;
      msg += "bobyqa stopped at round-off";
    } catch (const std::exception& e) {
      msg += fmt::format("local stage: {}", e.what());
    }
  }
  for (unsigned i = 0; i < n; ++i) d.full[d.free[i]] = xf[i];
  run.x = d.full;
  run.cost = nlopt_objective(n, xf.data(), nullptr, &d);
  run.evaluations = d.evaluations;
  run.termination = msg;
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

BandError band_error(const char* name) { return BandError{name, 0, 0.0, 0.0}; }

void add(BandError& b, double e) {
  ++b.count;
  b.rms += e * e;
  b.max = std::max(b.max, e);
}

void finish(BandError& b) { b.rms = b.count ? std::sqrt(b.rms / b.count) : 0.0; }

}  // namespace

const std::vector<std::string>& parameter_names(FitMode mode) {
  static const std::vector<std::string> per{"a1", "a2", "a3", "b1", "b2", "rho0", "p"};
  static const std::vector<std::string> fam{"k0", "k1", "k2", "k3", "k4", "k5",
                                            "k6", "k7", "k8", "k9", "rho0"};
  return mode == FitMode::per_material ? per : fam;
}

std::vector<double> published_parameters(FitMode mode) {
  if (mode == FitMode::m_family) {
    const laws::MFormula<double> f;
    std::vector<double> x(f.k.begin(), f.k.end());
    x.push_back(laws::kDefaultRho0);
    return x;
  }
  return {};  // per material: depends on m, see fit()
}

void default_bounds(FitMode mode, std::vector<double>& lo, std::vector<double>& hi) {
  if (mode == FitMode::per_material) {
    lo = {0.0, 0.0, 0.0, 1e-3, 1e-3, 0.3, 0.3};
    hi = {10.0, 50.0, 200.0, 20.0, 50.0, 0.99, 4.0};
    return;
  }
  lo.clear();
  hi.clear();
  for (double k : laws::MFormula<double>{}.k) {
    lo.push_back(0.1 * k);
    hi.push_back(10.0 * k);
  }
  lo.push_back(0.3);
  hi.push_back(0.99);
}

void FitOptions::validate(std::size_t n) const {
  const auto& names = parameter_names(mode);
  for (const auto& f : fixed)
    if (std::find(names.begin(), names.end(), f) == names.end()) {
      std::string all;
      for (const auto& s : names) all += (all.empty() ? "" : ", ") + s;
      throw InputError(fmt::format("fit: cannot fix unknown parameter '{}' (parameters: {})", f, all));
    }
  auto check = [&](const std::optional<std::vector<double>>& v, const char* what) {
    if (v && v->size() != n)
      throw InputError(fmt::format("fit: {} has {} values for {} parameters", what, v->size(), n));
  };
  check(start, "start");
  check(lower, "lower bounds");
  check(upper, "upper bounds");
  if (!(loss_scale > 0.0)) throw InputError("fit: loss scale must be > 0");
  if (!(stress_floor >= 0.0 && stress_floor < 1.0))
    throw InputError("fit: stress floor must be in [0, 1)");
  if (multistart < 1 || multistart > 1000) throw InputError("fit: multistart must be in [1, 1000]");
  if (global_evaluations < 1 || local_evaluations < 1)
    throw InputError("fit: NLopt evaluation budgets must be >= 1");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw InputError("fit: confidence must be in (0, 1)");
  if (!(rho_cap > 0.0 && rho_cap < 1.0)) throw InputError("fit: rho_cap must be in (0, 1)");
  if (!(axial_weight >= 0.0 && axial_weight <= 1e6))
    throw InputError(fmt::format("fit: axial weight = {} is outside [0, 1e6]", axial_weight));
  if (!(lateral_weight >= 0.0 && lateral_weight <= 1e6))
    throw InputError(fmt::format("fit: lateral weight = {} is outside [0, 1e6]", lateral_weight));
  if (axial_weight == 0.0 && lateral_weight == 0.0)
    throw InputError("fit: the axial and lateral weights are both 0: nothing to fit");
  if (!(rho_min >= 0.0 && rho_min < rho_max && rho_max <= 1.0))
    throw InputError(fmt::format("fit: density range [{}, {}] must satisfy 0 <= min < max <= 1", rho_min, rho_max));
  if (!(surface_fraction >= 0.0 && surface_fraction <= 1.0))
    throw InputError(fmt::format("fit: surface fraction = {} is outside [0, 1]", surface_fraction));
  if ((fit_surface_fraction || surface_fraction != 1.0) && !volume_conserving)
    throw InputError("fit: the surface fraction needs volume-conserving particles");
}

double log_relative_error(double x, double truth) {
  const double rel = std::abs(x - truth) / std::abs(truth);
  return rel == 0.0 ? 15.0 : std::min(15.0, -std::log10(rel));
}

std::vector<double> predict(const ReferenceCurve& c, const laws::HarthongCoeffs<double>& k,
                            const FitOptions& opt) {
  const Prepared p = prepare(c, opt, true);
  const auto s = predicted_stress<double>(p, k, opt);
  std::vector<double> out(c.rho.size(), 0.0);
  for (std::size_t j = 0; j < p.used.size(); ++j) out[p.used[j]] = s[j];
  return out;
}

namespace {
CurveError errors_of(const ReferenceCurve& c, const laws::HarthongCoeffs<double>& k,
                     const FitOptions& opt) {
  const Prepared p = prepare(c, opt);
  const auto both = predicted_stresses<double>(p, k, opt);
  const auto& s = both.axial;
  CurveError e{c.label(), 0, 0.0, 0.0,
               {band_error("rho<0.85"), band_error("0.85-0.95"), band_error("rho>0.95")},
               band_error("lateral")};
  // The lateral stress wherever the curve has one (a law without it is 100 % off there).
  for (std::size_t j = 0; j < both.lateral.size(); ++j) {
    const double ref = lateral_reference(c, p.used[j]);
    if (ref > 0.0) add(e.lateral, std::abs(both.lateral[j] / ref - 1.0));
  }
  finish(e.lateral);
  BandError all = band_error("all");
  for (std::size_t j = 0; j < s.size(); ++j) {
    const double rho = c.rho[p.used[j]];
    const double err = std::abs(s[j] / c.szz[p.used[j]] - 1.0);
    add(all, err);
    add(e.bands[rho < 0.85 ? 0 : rho <= 0.95 ? 1 : 2], err);
  }
  finish(all);
  for (auto& b : e.bands) finish(b);
  e.count = all.count;
  e.rms = all.rms;
  e.max = all.max;
  return e;
}
}  // namespace

std::vector<CurveError> curve_errors(const std::vector<ReferenceCurve>& curves, FitMode mode,
                                     const std::vector<double>& x, const FitOptions& opt) {
  std::vector<CurveError> out;
  for (const auto& c : curves)
    out.push_back(errors_of(c, coeffs_from_parameters(mode, x.data(), c.material.m), opt));
  return out;
}

std::vector<CurveError> published_errors(const std::vector<ReferenceCurve>& curves,
                                         const FitOptions& opt) {
  FitOptions pub = opt;
  pub.h_convention = laws::HConvention::half_overlap;  // the published law as physics.md reads it
  pub.volume_conserving = false;
  std::vector<CurveError> out;
  for (const auto& c : curves)
    out.push_back(errors_of(c, laws::HarthongCoeffs<double>::from_m(c.material.m), pub));
  return out;
}

double objective(const std::vector<ReferenceCurve>& curves, const FitOptions& opt,
                 const std::vector<double>& x, std::vector<double>* gradient) {
  std::vector<Prepared> prep;
  for (const auto& c : curves) prep.push_back(prepare(c, opt));
  std::vector<double> lo(x.size(), -INFINITY), hi(x.size(), INFINITY);
  CeresProblem cp(prep, opt, x, lo, hi, {});
  double cost = 0.0;
  if (!cp.problem->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, gradient, nullptr))
    throw SimulationError("fit: the objective could not be evaluated at this point");
  return cost;
}

namespace {
FitResult fit_coefficients(const std::vector<ReferenceCurve>& curves, const FitOptions& opt);
}

FitResult fit(const std::vector<ReferenceCurve>& curves, const FitOptions& opt) {
  if (curves.empty()) throw InputError("fit: no reference curve given");
  opt.validate(parameter_names(opt.mode).size());
  FitResult res;
  if (opt.volume_conserving && opt.fit_surface_fraction) {
    // The geometry (the free radius) does not depend on the coefficients, so the fraction is
    // found by a golden-section search on the best cost of the inner fit: its cost is smooth in
    // the fraction but the unit cell's derivative with respect to it is not available to Ceres.
    FitOptions o = opt;
    o.fit_surface_fraction = false;
    std::map<double, FitResult> fitted;  // the fractions whose inner fit ran
    std::map<double, double> costs;      // every fraction tried; INFINITY: not a candidate
    auto cost = [&](double f) {
      if (const auto it = costs.find(f); it != costs.end()) return it->second;
      o.surface_fraction = f;
      double c = INFINITY;
      try {
        c = fitted.emplace(f, fit_coefficients(curves, o)).first->second.runs.front().cost;
      } catch (const std::runtime_error&) {  // InputError, SimulationError: e.g. no lateral
      }                                      // stress at all at a small fraction
      return costs[f] = c;
    };
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    double a = 0.05, b = 1.0, x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = cost(x1), f2 = cost(x2);
    while (b - a > 0.01) {
      if (f1 < f2) {
        b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = cost(x1);
      } else {
        a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = cost(x2);
      }
    }
    for (double end : {0.05, 1.0}) cost(end);
    auto best = fitted.end();
    for (auto it = fitted.begin(); it != fitted.end(); ++it)
      if (best == fitted.end() || it->second.runs.front().cost < best->second.runs.front().cost) best = it;
    if (best == fitted.end()) throw SimulationError("fit: no surface fraction in [0.05, 1] could be fitted");
    std::vector<std::pair<double, double>> scan;  // before the best result is moved out
    for (const auto& [f, r] : fitted) scan.emplace_back(f, r.runs.front().cost);
    res = std::move(best->second);
    res.surface_fraction = best->first;
    res.surface_fraction_scan = std::move(scan);
    res.notes.push_back(fmt::format("surface fraction {:.3f} fitted by a golden-section search on [0.05, 1] "
                                    "(to 0.01; no interval)", res.surface_fraction));
  } else {
    res = fit_coefficients(curves, opt);
    res.surface_fraction = opt.surface_fraction;
  }
  if (opt.volume_conserving) {
    // The present pairwise law (rigid particles) fitted to the same data, for comparison.
    FitOptions rigid = opt;
    rigid.volume_conserving = false;
    rigid.fit_surface_fraction = false;
    rigid.surface_fraction = 1.0;
    rigid.lateral_weight = 0.0;  // rigid spheres load no lateral face of the SC die cell
    rigid.fit_density_exponent = false;  // the present pairwise law: the published form
    const FitResult r = fit_coefficients(curves, rigid);
    res.pairwise_error = r.fitted_error;
  }
  return res;
}

namespace {
FitResult fit_coefficients(const std::vector<ReferenceCurve>& curves, const FitOptions& opt) {
  const auto& names = parameter_names(opt.mode);
  const std::size_t n = names.size();
  opt.validate(n);
  if (opt.mode == FitMode::per_material)
    for (const auto& c : curves)
      if (c.material.m != curves[0].material.m || c.material.sigma0 != curves[0].material.sigma0)
        throw InputError(fmt::format("fit: per-material fit needs curves of one material, but {} "
                                     "has m = {}, sigma0 = {} MPa and {} has m = {}, sigma0 = {} "
                                     "MPa (use the m-family fit)",
                                     curves[0].file, curves[0].material.m,
                                     curves[0].material.sigma0 * 1e-6, c.file, c.material.m,
                                     c.material.sigma0 * 1e-6));

  std::vector<double> x0;
  if (opt.start) {
    x0 = *opt.start;
  } else if (opt.mode == FitMode::per_material) {
    const auto k = laws::HarthongCoeffs<double>::from_m(curves[0].material.m);
    x0 = {k.a1, k.a2, k.a3, k.b1, k.b2, k.rho0, k.p};
  } else {
    x0 = published_parameters(opt.mode);
  }
  std::vector<double> lo, hi;
  default_bounds(opt.mode, lo, hi);
  if (opt.lower) lo = *opt.lower;
  if (opt.upper) hi = *opt.upper;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(lo[i] <= x0[i] && x0[i] <= hi[i]))
      throw InputError(fmt::format("fit: start {} = {} is outside its bounds [{}, {}]", names[i],
                                   x0[i], lo[i], hi[i]));
  }
  std::vector<int> constant;
  for (std::size_t i = 0; i < n; ++i)
    if (std::find(opt.fixed.begin(), opt.fixed.end(), names[i]) != opt.fixed.end() ||
        (names[i] == "p" && !opt.fit_density_exponent))  // the published square unless freed
      constant.push_back(static_cast<int>(i));

  std::vector<Prepared> prep;
  for (const auto& c : curves) prep.push_back(prepare(c, opt));
  // A log residual needs a positive prediction: a cell whose law gives no lateral stress
  // (every pairwise law on the SC die cell) cannot have its lateral stress fitted that way.
  if (opt.residual == ResidualKind::log_ratio)
    for (const auto& p : prep) {
      if (p.lateral.empty()) continue;
      const auto s = predicted_stresses<double>(
          p, coeffs_from_parameters(opt.mode, x0.data(), p.curve->material.m), opt);
      for (int j : p.lateral)
        if (!(s.lateral[j] > 0.0))
          throw InputError(fmt::format(
              "fit: {}: the unit cell ({} {}) gives no lateral stress at rho {:.4f} with the start "
              "coefficients, so its log residual is undefined; fit the lateral stress with "
              "--residual relative, or leave its weight at 0",
              p.curve->file, unitcell::lattice_info(p.curve->lattice).name, path_name(p.curve->path),
              p.curve->rho[p.used[j]]));
    }

  FitResult res;
  res.mode = opt.mode;
  res.names = names;
  for (const auto& c : curves) res.curve_labels.push_back(c.label());
  if (opt.solver != Solver::nlopt) res.runs.push_back(run_ceres(prep, opt, x0, lo, hi, constant));
  if (opt.solver != Solver::ceres) res.runs.push_back(run_nlopt(prep, opt, x0, lo, hi, constant));
  const SolverRun* best = &res.runs[0];
  for (const auto& r : res.runs)
    if (r.cost < best->cost) best = &r;
  res.x = best->x;

  // Identifiability at the solution: columns of the (scaled) Jacobian with no sensitivity, or
  // directions of the smallest singular value, are reported instead of given an interval.
  res.fixed.assign(n, false);
  for (int i : constant) res.fixed[i] = true;
  res.identifiable.assign(n, true);
  CeresProblem at(prep, opt, res.x, lo, hi, constant);
  double cost = 0.0;
  ceres::CRSMatrix crs;
  at.problem->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, &crs);
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) jac(r, crs.cols[k]) = crs.values[k];
  res.n_residuals = crs.num_rows;
  std::vector<int> free;
  for (std::size_t i = 0; i < n; ++i)
    if (!res.fixed[i]) free.push_back(static_cast<int>(i));
  // A Jacobian from Evaluate is in the tangent space when a manifold is set: map columns back.
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(crs.num_rows, n);
  if (crs.num_cols == static_cast<int>(n)) {
    full = jac;
  } else {
    for (std::size_t c = 0; c < free.size() && static_cast<int>(c) < crs.num_cols; ++c)
      full.col(free[c]) = jac.col(c);
  }
  double max_norm = 0.0;
  for (int i : free) max_norm = std::max(max_norm, full.col(i).norm() * std::max(std::abs(res.x[i]), 1e-3));
  for (int i : free) {
    const double scaled = full.col(i).norm() * std::max(std::abs(res.x[i]), 1e-3);
    if (!(scaled > 1e-10 * max_norm)) {
      res.identifiable[i] = false;
      double rho_max = 0.0;
      for (const auto& c : curves) rho_max = std::max(rho_max, c.rho.back());
      res.notes.push_back(
          names[i] == "rho0" && rho_max < res.x[i]
              ? fmt::format("rho0 is not identifiable: every reference density is below it "
                            "(max rho {:.4f} < rho0 {:.4f}), so the data carry no information "
                            "on it; it stays at {:.4f} and has no interval",
                            rho_max, res.x[i], res.x[i])
              : fmt::format("{} is not identifiable: the residuals do not depend on it at the "
                            "solution; it has no interval",
                            names[i]));
    }
  }
  std::vector<int> ident_free;
  for (int i : free)
    if (res.identifiable[i]) ident_free.push_back(i);
  if (!ident_free.empty()) {
    Eigen::MatrixXd js(full.rows(), ident_free.size());
    for (std::size_t c = 0; c < ident_free.size(); ++c)
      js.col(c) = full.col(ident_free[c]) * std::max(std::abs(res.x[ident_free[c]]), 1e-3);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(js, Eigen::ComputeThinV);
    const auto& sv = svd.singularValues();
    if (sv(sv.size() - 1) < 1e-9 * sv(0)) {
      const Eigen::VectorXd v = svd.matrixV().col(sv.size() - 1);
      std::string which;
      for (std::size_t c = 0; c < ident_free.size(); ++c)
        if (std::abs(v(c)) > 0.3) {
          which += (which.empty() ? "" : ", ") + names[ident_free[c]];
          res.identifiable[ident_free[c]] = false;
        }
      res.notes.push_back(fmt::format("parameters {} are not separately identifiable from these "
                                      "data (condition number {:.2e}); they have no interval",
                                      which, sv(0) / sv(sv.size() - 1)));
    }
  }
  for (int i : free)
    if (res.x[i] <= lo[i] + 1e-9 * std::max(1.0, std::abs(lo[i])) ||
        res.x[i] >= hi[i] - 1e-9 * std::max(1.0, std::abs(hi[i])))
      res.notes.push_back(fmt::format("{} = {:.6g} is at its bound [{}, {}]: its interval ignores "
                                      "the bound",
                                      names[i], res.x[i], lo[i], hi[i]));
  std::vector<int> hold = constant;
  for (int i : free)
    if (!res.identifiable[i]) hold.push_back(i);
  std::sort(hold.begin(), hold.end());
  res.n_free = static_cast<int>(n - hold.size());
  const int dof = res.n_residuals - res.n_free;
  res.std_error.assign(n, NAN);
  res.ci_low.assign(n, NAN);
  res.ci_high.assign(n, NAN);
  res.residual_sigma = dof > 0 ? std::sqrt(2.0 * best->cost / dof) : NAN;
  if (res.n_free > 0 && dof > 0) {
    CeresProblem cov_problem(prep, opt, res.x, lo, hi, hold);
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks{
        {cov_problem.x.data(), cov_problem.x.data()}};
    if (cov.Compute(blocks, cov_problem.problem.get())) {
      std::vector<double> c(n * n);
      cov.GetCovarianceBlock(cov_problem.x.data(), cov_problem.x.data(), c.data());
      const double s2 = 2.0 * best->cost / dof;  // GetCovarianceBlock is unscaled
      const double t = gsl_cdf_tdist_Pinv(0.5 + 0.5 * opt.confidence, dof);
      for (std::size_t i = 0; i < n; ++i) {
        if (std::find(hold.begin(), hold.end(), static_cast<int>(i)) != hold.end()) continue;
        res.std_error[i] = std::sqrt(std::max(0.0, c[i * n + i] * s2));
        res.ci_low[i] = res.x[i] - t * res.std_error[i];
        res.ci_high[i] = res.x[i] + t * res.std_error[i];
      }
    } else {
      res.notes.push_back("the covariance could not be computed (rank-deficient Jacobian)");
    }
  } else if (dof <= 0) {
    res.notes.push_back(fmt::format("{} residuals for {} free parameters: no error estimate",
                                    res.n_residuals, res.n_free));
  }
  // Per material the bounds keep a1, a2, a3 >= 0, so S >= 0; the m-family's allow a1 = k0 -
  // k1/m < 0 for small m. Coefficients with S < 0 somewhere in the law's domain would make the
  // loading force attractive: said here, refused where they are used (LawOptions).
  for (const auto& c : curves) {
    const auto k = coeffs_from_parameters(opt.mode, res.x.data(), c.material.m);
    const auto s = laws::harthong_s_minimum(k, opt.rho_cap);
    if (s.s < 0.0)
      res.notes.push_back(fmt::format("the fitted coefficients give S = {:.4g} < 0 at rho = {:.4g}, "
                                      "h/R = {:.4g} for m = {} ({}): Densa refuses them for this "
                                      "material; tighten the bounds or fix parameters",
                                      s.s, s.rho, s.h_over_r, c.material.m, c.file));
  }
  res.fitted_error = curve_errors(curves, opt.mode, res.x, opt);
  res.published_error = published_errors(curves, opt);
  return res;
}
}  // namespace

}  // namespace densa::fit
