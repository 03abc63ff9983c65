// densa fit: refit the Harthong coefficients against reference curves.
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>

#include "apps/commands.hpp"
#include "apps/runs.hpp"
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

struct FitCli {
  FitArgs args;
  std::vector<std::string> data;
  std::string out, plot, report;
};

void run(const FitCli& cli, const Context& ctx) {
  const FitArgs& a = cli.args;
  const fit::FitOptions opt = fit_options(a);

  std::vector<fit::ReferenceCurve> curves;
  for (const auto& f : cli.data) curves.push_back(fit::read_reference_curve(f));
  std::fprintf(stderr, "densa fit: %zu curves, %s fit, solver %s\n", curves.size(),
               a.mode.c_str(), a.solver.c_str());
  const auto r = fit::fit(curves, opt);
  const auto prov = io::provenance("densa fit", ctx.command_line);
  io::write_text_atomic(cli.out, fit::coeffs_json(r, opt, curves, prov));
  const std::string summary = fit::summary_text(r, opt, curves);
  const std::string report = cli.report.empty()
                                 ? std::filesystem::path(cli.out).replace_extension(".txt").string()
                                 : cli.report;
  std::string header;
  for (const auto& [k, v] : prov) header += fmt::format("# {}: {}\n", k, v);
  io::write_text_atomic(report, header + summary);
  std::fputs(summary.c_str(), stderr);
  std::fprintf(stderr, "densa fit: coefficients -> %s, summary -> %s\n", cli.out.c_str(),
               report.c_str());
  if (!cli.plot.empty() && fit::plot_fit(cli.plot, r, opt, curves))
    std::fprintf(stderr, "densa fit: plot -> %s\n", cli.plot.c_str());
}

}  // namespace

void register_fit(CLI::App& app, const Context& ctx) {
  auto* cmd = app.add_subcommand("fit", fit_command_summary("fit"));
  auto cli = std::make_shared<FitCli>();
  FitArgs* a = &cli->args;
  cmd->add_option("--data", cli->data, "Reference curve files (curve format with material, "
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
  cmd->add_option("--out", cli->out, "Coefficients file (JSON)")->required();
  cmd->add_option("--report", cli->report, "Summary text (default: OUT with .txt)");
  cmd->add_option("--plot", cli->plot, "PNG overlaying references, published and fitted law");
  cmd->callback([cli, &ctx] { run(*cli, ctx); });
}

}  // namespace densa::apps
