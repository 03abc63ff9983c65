#include "fit/report.hpp"

#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dem/io/plot.hpp"
#include "dem/common/law_model.hpp"

namespace densa::fit {
namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

nlohmann::json errors_json(const std::vector<CurveError>& errs) {
  auto a = nlohmann::json::array();
  for (const auto& e : errs) {
    nlohmann::json b = nlohmann::json::object();
    for (const auto& band : e.bands)
      b[band.band] = {{"points", band.count}, {"rms", band.rms}, {"max", band.max}};
    nlohmann::json item{{"curve", e.label}, {"points", e.count}, {"rms", e.rms}, {"max", e.max}, {"bands", b}};
    if (e.lateral.count > 0)
      item["lateral"] = {{"points", e.lateral.count}, {"rms", e.lateral.rms}, {"max", e.lateral.max}};
    a.push_back(item);
  }
  return a;
}

}  // namespace

namespace {
// One row per stress column (isostatic szz; die szz and lateral), one column per law: the fit,
// the same fit with rigid particles (volume-conserving fits), and the published law.
std::string column_table(const FitResult& r, const FitOptions& opt,
                         const std::vector<ReferenceCurve>& curves) {
  const bool pair = !r.pairwise_error.empty();
  std::string s = fmt::format("\nError per column, rho in [{}, {}]: rms / max of |s_pred/s_ref - 1|\n",
                              opt.rho_min, opt.rho_max);
  s += fmt::format("{:<34} {:>17} {:>17} {:>17}\n", "curve, column",
                   opt.volume_conserving ? "fitted (vol.-cons.)" : "fitted", pair ? "pairwise fit" : "",
                   "published");
  auto cell = [](const BandError& b) {
    return b.count == 0 ? std::string("-") : fmt::format("{:.3f}/{:.3f}", b.rms, b.max);
  };
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const auto& f = r.fitted_error[c];
    const auto& p = r.published_error[c];
    const std::string name = fmt::format("{} {} {}", curves[c].material.name, name_of(unitcell::kLatticeNames, curves[c].lattice),
                                         path_name(curves[c].path));
    BandError fa{"axial", f.count, f.rms, f.max}, pa{"axial", p.count, p.rms, p.max}, qa{}, ql{};
    if (pair) {
      const auto& q = r.pairwise_error[c];
      qa = {"axial", q.count, q.rms, q.max};
      ql = q.lateral;
    }
    s += fmt::format("{:<34} {:>17} {:>17} {:>17}\n", name + ", axial", cell(fa), pair ? cell(qa) : "", cell(pa));
    if (f.lateral.count > 0)
      s += fmt::format("{:<34} {:>17} {:>17} {:>17}\n", name + ", lateral", cell(f.lateral),
                       pair ? cell(ql) : "", cell(p.lateral));
  }
  if (!r.surface_fraction_scan.empty()) {
    s += "surface fraction search (fraction: cost):";
    for (const auto& [f, c] : r.surface_fraction_scan) s += fmt::format(" {:.3f}: {:.4g};", f, c);
    s += "\n";
  }
  return s;
}
}  // namespace

const char* mode_name(FitMode m) { return m == FitMode::per_material ? "per-material" : "m-family"; }

std::string coeffs_json(const FitResult& r, const FitOptions& opt,
                        const std::vector<ReferenceCurve>& curves, const io::Meta& prov) {
  nlohmann::json j;
  for (const auto& [k, v] : prov) j[k] = v;
  j["law"] = "harthong";
  j["fit"] = mode_name(r.mode);
  j["h_convention"] = h_convention_name(opt.h_convention);
  j["particles"] = opt.volume_conserving ? "volume-conserving" : "rigid";
  if (opt.volume_conserving) j["surface_fraction"] = r.surface_fraction;
  j["rho_range"] = {opt.rho_min, opt.rho_max};
  j["residual"] = opt.residual == ResidualKind::log_ratio ? "log(s_pred/s_ref)" : "s_pred/s_ref - 1";
  j["loss"] = opt.loss == Loss::none ? "none" : opt.loss == Loss::huber ? "huber" : "cauchy";
  j["seed"] = opt.seed;
  nlohmann::json params = nlohmann::json::object();
  for (std::size_t i = 0; i < r.names.size(); ++i)
    params[r.names[i]] = {{"value", r.x[i]},
                          {"std_error", number_or_null(r.std_error[i])},
                          {"ci_low", number_or_null(r.ci_low[i])},
                          {"ci_high", number_or_null(r.ci_high[i])},
                          {"fixed", static_cast<bool>(r.fixed[i])},
                          {"identifiable", static_cast<bool>(r.identifiable[i])}};
  j["parameters"] = params;
  j["confidence"] = opt.confidence;
  if (r.mode == FitMode::per_material) {
    j["coefficients"] = {{"a1", r.x[0]}, {"a2", r.x[1]}, {"a3", r.x[2]},
                         {"b1", r.x[3]}, {"b2", r.x[4]}, {"rho0", r.x[5]}, {"p", r.x[6]}};
  } else {
    nlohmann::json mf;
    for (int i = 0; i < 10; ++i) mf[fmt::format("k{}", i)] = r.x[i];
    mf["rho0"] = r.x[10];
    j["m_formula"] = mf;
    auto by_m = nlohmann::json::array();
    for (const auto& c : curves) {
      const auto k = coeffs_from_parameters(r.mode, r.x.data(), c.material.m);
      by_m.push_back({{"material", c.material.name}, {"m", c.material.m}, {"a1", k.a1},
                      {"a2", k.a2}, {"a3", k.a3}, {"b1", k.b1}, {"b2", k.b2}, {"rho0", k.rho0}});
    }
    j["coefficients_for_data"] = by_m;
  }
  auto data = nlohmann::json::array();
  for (const auto& c : curves)
    data.push_back({{"file", c.file}, {"source", c.source}, {"material", c.material.name},
                    {"m", c.material.m}, {"sigma0_MPa", c.material.sigma0 * 1e-6},
                    {"path", std::string(path_name(c.path))},
                    {"points", c.rho.size()}});
  j["data"] = data;
  j["error_fitted"] = errors_json(r.fitted_error);
  j["error_published"] = errors_json(r.published_error);
  auto runs = nlohmann::json::array();
  for (const auto& run : r.runs)
    runs.push_back({{"solver", run.solver}, {"cost", run.cost}, {"curve_evaluations", run.evaluations},
                    {"wall_seconds", run.wall_seconds}, {"converged", run.converged},
                    {"termination", run.termination}});
  j["solvers"] = runs;
  j["residual_sigma"] = number_or_null(r.residual_sigma);
  j["residuals"] = r.n_residuals;
  j["notes"] = r.notes;
  return j.dump(2) + "\n";
}

std::string summary_text(const FitResult& r, const FitOptions& opt,
                         const std::vector<ReferenceCurve>& curves) {
  std::string s = fmt::format("Harthong law, {} fit, h = {}, {} particles, {} residuals, {} free parameters\n",
                              mode_name(r.mode), h_convention_name(opt.h_convention),
                              opt.volume_conserving ? "volume-conserving" : "rigid",
                              r.n_residuals, r.n_free);
  s += fmt::format("{:<6} {:>13} {:>11} {:>27}\n", "param", "value", "std error",
                   fmt::format("{:.0f} % interval", 100 * opt.confidence));
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    std::string tag = r.fixed[i] ? "fixed" : !r.identifiable[i] ? "not identifiable" : "";
    s += fmt::format("{:<6} {:>13.6g} {:>11.3g} {:>27} {}\n", r.names[i], r.x[i], r.std_error[i],
                     std::isfinite(r.ci_low[i])
                         ? fmt::format("[{:.6g}, {:.6g}]", r.ci_low[i], r.ci_high[i])
                         : std::string("-"),
                     tag);
  }
  s += "\nRelative error of the axial stress, fitted (published) law: rms / max\n";
  s += fmt::format("{:<48} {:>19} {:>19} {:>19} {:>19}\n", "curve", "all", "rho<0.85", "0.85-0.95",
                   "rho>0.95");
  auto cell = [](const BandError& f, const BandError& p) {
    if (f.count == 0) return std::string("-");
    return fmt::format("{:.3f}/{:.3f} ({:.2f})", f.rms, f.max, p.rms);
  };
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const auto& f = r.fitted_error[c];
    const auto& p = r.published_error[c];
    s += fmt::format("{:<48} {:>19} {:>19} {:>19} {:>19}\n", f.label,
                     fmt::format("{:.3f}/{:.3f} ({:.2f})", f.rms, f.max, p.rms),
                     cell(f.bands[0], p.bands[0]), cell(f.bands[1], p.bands[1]),
                     cell(f.bands[2], p.bands[2]));
  }
  bool lateral = false;
  for (const auto& f : r.fitted_error) lateral = lateral || f.lateral.count > 0;
  if (lateral) {
    s += fmt::format("\nRelative error of the lateral stress (sxx + syy)/2 of the die curves, fitted "
                     "(published) law, weight {}: rms / max\n",
                     opt.lateral_weight);
    for (std::size_t c = 0; c < curves.size(); ++c) {
      const auto& f = r.fitted_error[c].lateral;
      if (f.count == 0) continue;
      s += fmt::format("{:<48} {:>19}{}\n", r.fitted_error[c].label,
                       fmt::format("{:.3f}/{:.3f} ({:.2f})", f.rms, f.max, r.published_error[c].lateral.rms),
                       f.max == 1.0 && f.rms == 1.0 ? "  (the unit cell carries no lateral stress)" : "");
    }
  }
  s += column_table(r, opt, curves);
  s += "\n";
  for (const auto& run : r.runs)
    s += fmt::format("{}: cost {:.6e}, {} curve evaluations, {:.3f} s, {}\n", run.solver, run.cost,
                     run.evaluations, run.wall_seconds, run.termination);
  if (r.runs.size() == 2) {
    double maxrel = 0.0;
    for (std::size_t i = 0; i < r.x.size(); ++i)
      maxrel = std::max(maxrel, std::abs(r.runs[0].x[i] - r.runs[1].x[i]) /
                                    std::max(std::abs(r.runs[1].x[i]), 1.0));
    s += fmt::format("ceres and nlopt solutions differ by at most {:.2e} (relative, or absolute "
                     "below 1); costs {:.6e} and {:.6e}\n",
                     maxrel, r.runs[0].cost, r.runs[1].cost);
  }
  for (const auto& n : r.notes) s += "note: " + n + "\n";
  return s;
}

bool plot_fit(const std::string& png, const FitResult& r, const FitOptions& opt,
              const std::vector<ReferenceCurve>& curves) {
  io::PlotSpec spec{fmt::format("Harthong law fit ({}, h = {})", mode_name(r.mode),
                                h_convention_name(opt.h_convention)),
                    "relative density", "axial stress szz [MPa]", true, {}};
  FitOptions pub = opt;
  pub.h_convention = laws::HConvention::half_overlap;
  pub.volume_conserving = false;
  for (const auto& c : curves) {
    auto mpa = [](std::vector<double> v) {
      for (auto& x : v) x *= 1e-6;
      return v;
    };
    const std::string name = fmt::format("{} {}", c.material.name,
                                         c.path == PathKind::isostatic ? "iso" : "die");
    std::vector<double> rr, ss;
    const auto fitted = predict(c, coeffs_from_parameters(r.mode, r.x.data(), c.material.m), opt);
    const auto published = predict(c, laws::HarthongCoeffs<double>::from_m(c.material.m), pub);
    spec.series.push_back({name + " reference", c.rho, mpa(c.szz), "points pt 7 ps 0.6"});
    spec.series.push_back({name + " published", c.rho, mpa(published), "lines lw 1 dt 2"});
    spec.series.push_back({name + " fitted", c.rho, mpa(fitted), "lines lw 2"});
  }
  return io::plot(png, spec);
}

}  // namespace densa::fit
