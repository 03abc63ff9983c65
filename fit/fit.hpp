#pragma once
// Refitting the Harthong law: coefficients that make the unit cell reproduce reference curves.
//
// Residual of point i of curve c (on the curve's own lattice and path, at its own densities):
//   log residual      r = w_c log(s_pred / s_ref)          (default: scale-free, noise-additive)
//   relative residual r = w_c (s_pred / s_ref - 1)
// with s the axial stress szz, w_c = sqrt(axial weight x curve weight / n_c) so every curve
// counts equally; die curves with lateral data add the same residuals of (sxx + syy)/2 with the
// lateral weight in place of the axial one.
// Points below the lattice's touching density, or with s_ref under stress_floor * max(s_ref),
// are left out (their relative error is undefined).
//
// Parameters: per material  x = (a1, a2, a3, b1, b2, rho0, p), p (the density exponent, 2 as
//                            published) held unless fit_density_exponent;
//             m-family      x = (k0 .. k9, rho0), the constants of the m-formulas
//             a1 = k0 - k1/m, a2 = k2/(1 + k3/m) - k4, a3 = k5 (1 - k6/m), b1 = k7 (1 + k8/m),
//             b2 = k9, fitted to curves of several m at once.
// Any subset may be held fixed; bounds keep b > 0 and rho0 in (0.3, 0.99).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "dem/laws/harthong.hpp"
#include "dem/common/names.hpp"
#include "fit/reference_curve.hpp"

namespace densa::fit {

enum class FitMode { per_material, m_family };
enum class Solver { ceres, nlopt, both };
enum class ResidualKind { log_ratio, relative };
enum class Loss { none, huber, cauchy };
enum class GlobalAlgorithm { crs2, isres, direct };

inline constexpr std::array<Named<FitMode>, 2> kFitModeNames{
    {{"per-material", FitMode::per_material}, {"m-family", FitMode::m_family}}};
inline constexpr std::array<Named<Solver>, 3> kSolverNames{
    {{"ceres", Solver::ceres}, {"nlopt", Solver::nlopt}, {"both", Solver::both}}};
inline constexpr std::array<Named<ResidualKind>, 2> kResidualNames{
    {{"log", ResidualKind::log_ratio}, {"relative", ResidualKind::relative}}};
inline constexpr std::array<Named<Loss>, 3> kLossNames{
    {{"none", Loss::none}, {"huber", Loss::huber}, {"cauchy", Loss::cauchy}}};
inline constexpr std::array<Named<GlobalAlgorithm>, 3> kGlobalNames{
    {{"crs2", GlobalAlgorithm::crs2}, {"isres", GlobalAlgorithm::isres},
     {"direct", GlobalAlgorithm::direct}}};

struct FitOptions {
  FitMode mode = FitMode::per_material;
  Solver solver = Solver::ceres;
  ResidualKind residual = ResidualKind::log_ratio;
  Loss loss = Loss::none;
  double loss_scale = 0.05;           // in residual units (log or relative)
  laws::HConvention h_convention = laws::HConvention::half_overlap;
  double rho_cap = laws::kDefaultRhoCap;
  bool volume_conserving = false;     // the unit cell's particles keep their volume (physics.md)
  double surface_fraction = 1.0;      // with it: the part of the cut-off volume that moves out
  bool fit_surface_fraction = false;  // with it: fit surface_fraction too (outer 1D search)
  bool fit_density_exponent = false;  // per material: fit p, the density excess's exponent
  double rho_min = 0.0, rho_max = 1.0;  // the points fitted and reported
  std::vector<std::string> fixed;     // parameter names held at their start values
  std::optional<std::vector<double>> start;  // default: the published values
  std::optional<std::vector<double>> lower, upper;  // default: default_bounds()
  double stress_floor = 0.01;         // leave out points below this fraction of the curve max
  // Weights of the stress columns: the axial stress szz, and the lateral stress (sxx + syy)/2
  // of die curves that carry it. The lateral weight is 0 by default: no pairwise law loads the
  // lateral faces of the SC die cell (issue #12); its error is reported whatever the weight.
  double axial_weight = 1.0;
  double lateral_weight = 0.0;
  int multistart = 1;                 // Ceres: extra random starts inside the bounds
  GlobalAlgorithm global = GlobalAlgorithm::crs2;
  int global_evaluations = 3000;      // NLopt global stage budget
  int local_evaluations = 20000;      // NLopt local polish (BOBYQA) budget
  unsigned seed = 1;                  // every random choice (multistart, NLopt)
  double confidence = 0.95;           // level of the reported intervals

  void validate(std::size_t n_params) const;
};

const std::vector<std::string>& parameter_names(FitMode mode);
std::vector<double> published_parameters(FitMode mode);
void default_bounds(FitMode mode, std::vector<double>& lower, std::vector<double>& upper);

// Coefficients for hardening exponent m from a parameter vector of size P (7: per material,
// 11: m-family).
template <int P, class T>
laws::HarthongCoeffs<T> coeffs_from_parameters(const T* x, double m) {
  static_assert(P == 7 || P == 11);
  if constexpr (P == 7) {
    return {x[0], x[1], x[2], x[3], x[4], x[5], x[6]};
  } else {
    laws::MFormula<T> f;
    for (int i = 0; i < 10; ++i) f.k[i] = x[i];
    return laws::HarthongCoeffs<T>::from_m(T(m), f, x[10]);
  }
}

inline laws::HarthongCoeffs<double> coeffs_from_parameters(FitMode mode, const double* x, double m) {
  return mode == FitMode::per_material ? coeffs_from_parameters<7>(x, m)
                                       : coeffs_from_parameters<11>(x, m);
}

struct BandError {
  std::string band;  // "rho<0.85", "0.85-0.95", "rho>0.95"
  int count = 0;
  double rms = 0.0, max = 0.0;  // relative stress error |s_pred/s_ref - 1|
};

struct CurveError {
  std::string label;
  int count = 0;
  double rms = 0.0, max = 0.0;  // axial stress
  std::vector<BandError> bands;
  BandError lateral{"lateral", 0, 0.0, 0.0};  // die curves with sxx: (sxx + syy)/2, all points
};

struct SolverRun {
  std::string solver;   // "ceres", "nlopt crs2 + bobyqa"
  std::vector<double> x;
  double cost = 0.0;    // 1/2 sum r^2
  long evaluations = 0; // objective (residual-vector) evaluations
  double wall_seconds = 0.0;
  std::string termination;
  bool converged = false;
};

struct FitResult {
  FitMode mode{};
  std::vector<std::string> names;
  std::vector<double> x;                  // the reported solution (best run)
  std::vector<double> std_error;          // NaN where fixed or not identifiable
  std::vector<double> ci_low, ci_high;    // confidence intervals (level: options.confidence)
  std::vector<bool> fixed, identifiable;
  std::vector<std::string> notes;         // identifiability and other warnings
  std::vector<SolverRun> runs;            // one per solver (two with Solver::both)
  int n_residuals = 0, n_free = 0;
  double residual_sigma = 0.0;            // sqrt(2 cost / (n - p))
  std::vector<CurveError> fitted_error, published_error;
  // Volume-conserving fits: the surface fraction used (fitted or given), the search's
  // (fraction, cost) pairs, and the errors of the same fit with rigid particles (the present
  // pairwise law) for comparison.
  double surface_fraction = 1.0;
  std::vector<std::pair<double, double>> surface_fraction_scan;
  std::vector<CurveError> pairwise_error;
  std::vector<std::string> curve_labels;
};

// Fits; throws InputError for inconsistent data or options.
FitResult fit(const std::vector<ReferenceCurve>& curves, const FitOptions& opt);

// The objective 1/2 sum rho(r^2) at x and, when asked, its gradient by automatic
// differentiation through the unit cell (what Ceres uses).
double objective(const std::vector<ReferenceCurve>& curves, const FitOptions& opt,
                 const std::vector<double>& x, std::vector<double>* gradient = nullptr);

// Relative errors of the unit cell with coefficients for each curve's m.
std::vector<CurveError> curve_errors(const std::vector<ReferenceCurve>& curves, FitMode mode,
                                     const std::vector<double>& x, const FitOptions& opt);
std::vector<CurveError> published_errors(const std::vector<ReferenceCurve>& curves,
                                         const FitOptions& opt);

// The unit-cell prediction of curve c's axial stress at its densities (Pa), for plots.
std::vector<double> predict(const ReferenceCurve& c, const laws::HarthongCoeffs<double>& k,
                            const FitOptions& opt);

// Log relative error of x against a known truth, as Ceres scores itself on the NIST problems:
// LRE = -log10(|x - truth| / |truth|), capped at 15.
double log_relative_error(double x, double truth);

}  // namespace densa::fit
