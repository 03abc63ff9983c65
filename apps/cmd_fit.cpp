// densa fit: refit the Harthong coefficients against reference curves.
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>

#include "apps/commands.hpp"
#include "dem/common/law_model.hpp"
#include "dem/common/names.hpp"
#include "dem/common/error.hpp"
#include "dem/io/coeffs_file.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/provenance.hpp"
#include "fit/fit.hpp"
#include "fit/report.hpp"

namespace densa::apps {
namespace {

struct FitArgs {
  std::vector<std::string> data;
  std::string mode = "per-material";
  std::string solver = "ceres";
  std::string residual = "log";
  std::string loss = "none";
  double loss_scale = 0.05;
  std::string h_convention = "delta/2";
  std::string fix;
  std::string global = "crs2";
  int multistart = 4;
  unsigned seed = 1;
  double stress_floor = 0.01;
  double axial_weight = 1.0, lateral_weight = 0.0;
  bool volume_conserving = false;
  double surface_fraction = 1.0;
  bool fit_surface_fraction = false;
  bool fit_density_exponent = false;
  std::string rho_range = "0,1";
  std::string out, plot, report;
};

void run(const FitArgs& a, const Context& ctx) {
  fit::FitOptions opt;
  opt.mode = parse_name(fit::kFitModeNames, a.mode, "--fit");
  opt.solver = parse_name(fit::kSolverNames, a.solver, "--solver");
  opt.residual = parse_name(fit::kResidualNames, a.residual, "--residual");
  opt.loss = parse_name(fit::kLossNames, a.loss, "--loss");
  opt.global = parse_name(fit::kGlobalNames, a.global, "--global");
  opt.loss_scale = a.loss_scale;
  opt.h_convention = parse_name(laws::kHConventionNames, a.h_convention, "--h-convention");
  opt.multistart = a.multistart;
  opt.seed = a.seed;
  opt.stress_floor = a.stress_floor;
  opt.axial_weight = a.axial_weight;
  opt.lateral_weight = a.lateral_weight;
  opt.volume_conserving = a.volume_conserving;
  opt.surface_fraction = a.surface_fraction;
  opt.fit_surface_fraction = a.fit_surface_fraction;
  opt.fit_density_exponent = a.fit_density_exponent;
  {
    const auto comma = a.rho_range.find(',');
    try {
      if (comma == std::string::npos) throw std::invalid_argument("");
      opt.rho_min = std::stod(a.rho_range.substr(0, comma));
      opt.rho_max = std::stod(a.rho_range.substr(comma + 1));
    } catch (const std::exception&) {
      throw InputError(fmt::format("--rho-range '{}' must be MIN,MAX (e.g. 0.6,0.97)", a.rho_range));
    }
  }
  std::stringstream fs(a.fix);
  for (std::string item; std::getline(fs, item, ',');)
    if (!item.empty()) opt.fixed.push_back(item);

  std::vector<fit::ReferenceCurve> curves;
  for (const auto& f : a.data) curves.push_back(fit::read_reference_curve(f));
  std::fprintf(stderr, "densa fit: %zu curves, %s fit, solver %s\n", curves.size(),
               a.mode.c_str(), a.solver.c_str());
  const auto r = fit::fit(curves, opt);
  const auto prov = io::provenance("densa fit", ctx.command_line);
  io::write_text_atomic(a.out, fit::coeffs_json(r, opt, curves, prov));
  const std::string summary = fit::summary_text(r, opt, curves);
  const std::string report = a.report.empty()
                                 ? std::filesystem::path(a.out).replace_extension(".txt").string()
                                 : a.report;
  std::string header;
  for (const auto& [k, v] : prov) header += fmt::format("# {}: {}\n", k, v);
  io::write_text_atomic(report, header + summary);
  std::fputs(summary.c_str(), stderr);
  std::fprintf(stderr, "densa fit: coefficients -> %s, summary -> %s\n", a.out.c_str(),
               report.c_str());
  if (!a.plot.empty() && fit::plot_fit(a.plot, r, opt, curves))
    std::fprintf(stderr, "densa fit: plot -> %s\n", a.plot.c_str());
}

}  // namespace

void register_fit(CLI::App& app, const Context& ctx) {
  auto* cmd = app.add_subcommand("fit", "Refit the Harthong coefficients against reference curves "
                                        "(Ceres autodiff through the unit cell, NLopt global)");
  auto a = std::make_shared<FitArgs>();
  cmd->add_option("--data", a->data, "Reference curve files (curve format with material, "
                                     "lattice, path, source metadata)")
      ->required();
  cmd->add_option("--fit", a->mode, "per-material (a1..b2, rho0) or m-family (k0..k9, rho0)")
      ->capture_default_str();
  cmd->add_option("--solver", a->solver, "ceres, nlopt or both")->capture_default_str();
  cmd->add_option("--residual", a->residual, "log (log ratio) or relative")->capture_default_str();
  cmd->add_option("--loss", a->loss, "none, huber or cauchy (robust, for experiments)")
      ->capture_default_str();
  cmd->add_option("--loss-scale", a->loss_scale, "Robust loss scale, in residual units")
      ->capture_default_str();
  cmd->add_option("--h-convention", a->h_convention, "delta/2 or delta: fixed for the fit")
      ->capture_default_str();
  cmd->add_option("--fix", a->fix, "Comma-separated parameters held at the published value");
  cmd->add_option("--global", a->global, "NLopt global stage: crs2, isres, direct")
      ->capture_default_str();
  cmd->add_option("--multistart", a->multistart, "Ceres random restarts (in the bounds)")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed of every random choice")->capture_default_str();
  cmd->add_option("--stress-floor", a->stress_floor,
                  "Leave out points below this fraction of the curve's maximum stress")
      ->capture_default_str();
  cmd->add_option("--axial-weight", a->axial_weight, "Weight of the axial stress szz residuals")
      ->capture_default_str();
  cmd->add_flag("--volume-conserving", a->volume_conserving,
               "Fit with volume-conserving particles (the free radius keeps each sphere's volume; "
               "lateral contacts of the die cell form by themselves)");
  cmd->add_option("--surface-fraction", a->surface_fraction,
                  "With --volume-conserving: fraction of the cut-off volume that raises the free "
                  "radius, in [0, 1]")
      ->capture_default_str();
  cmd->add_flag("--fit-surface-fraction", a->fit_surface_fraction,
               "With --volume-conserving: fit the surface fraction too (1D search around the fit)");
  cmd->add_flag("--fit-density-exponent", a->fit_density_exponent,
               "Per material: fit p, the exponent of the density excess [max(0, rho - rho0)]^p "
               "(2 in the published law)");
  cmd->add_option("--rho-range", a->rho_range,
                  "MIN,MAX: the densities fitted and reported (default all)")
      ->capture_default_str();
  cmd->add_option("--lateral-weight", a->lateral_weight,
                  "Weight of the lateral stress (sxx + syy)/2 of die curves (0: reported, not "
                  "fitted; no pairwise law loads the SC die cell's lateral faces)")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Coefficients file (JSON)")->required();
  cmd->add_option("--report", a->report, "Summary text (default: OUT with .txt)");
  cmd->add_option("--plot", a->plot, "PNG overlaying references, published and fitted law");
  cmd->callback([a, &ctx] { run(*a, ctx); });
}

}  // namespace densa::apps
