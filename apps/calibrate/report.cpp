// The calibration report: OUT/report.md with its plots, every number with the command that
// gives it on its own.
#include <cmath>
#include <filesystem>
#include <fmt/format.h>

#include "apps/calibrate/calibrate.hpp"
#include "apps/validate/pipeline.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/plot.hpp"
#include "fit/report.hpp"

namespace densa::apps::calibrate {
namespace fs = std::filesystem;
namespace {

std::string pct(double v) { return std::isfinite(v) ? fmt::format("{:.1f} %", 100 * v) : "-"; }
std::string num(double v, int digits = 2) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "-"; }

// Where the law holds and where it does not, in one paragraph.
std::string verdict(const CalibrationReport& r) {
  // The axial bands decide; the die's lateral stress is judged apart when it was not fitted
  // (a pairwise law on the SC die cell gives none).
  const bool lateral_fitted = r.fit_options.lateral_weight > 0;
  auto is_lateral = [](const TrustRow& t) { return t.band.rfind("lateral", 0) == 0; };
  std::string outside, lateral;
  double worst = 0;
  for (const auto& t : r.trust) {
    if (is_lateral(t) && !lateral_fitted) {
      lateral = fmt::format(" The die's lateral stress is {} off at most (not fitted: no pairwise law "
                            "loads the lateral faces of the SC die cell), so the law does not give the "
                            "die-wall stress of a compact from this fit.", pct(t.max));
      continue;
    }
    worst = std::max(worst, t.max);
    if (!t.within())
      outside += fmt::format("{}{} {} (max {}, tolerance {})", outside.empty() ? "" : "; ", t.path, t.band,
                             pct(t.max), pct(t.tolerance));
  }
  std::string md = "## Verdict\n\n";
  if (outside.empty())
    md += fmt::format("The fitted law reproduces both FE curves within the tolerance in every density "
                      "band fitted (worst {}).", pct(worst));
  else
    md += "The fitted law is outside the tolerance in: " + outside + ". Use it there with that error "
          "in mind, or refit with weights (--axial-weight, --lateral-weight) or a narrower range.";
  md += lateral;
  for (const auto& n : r.fit.notes) md += " " + n + ".";
  int capped = 0;
  for (const auto& d : r.dem) capped += d.rho_capped_steps > 0;
  md += fmt::format(" The DEM ran the law on {} random packings without instability{}.\n\n", r.dem.size(),
                    capped ? fmt::format(" ({} of them read rho at its cap)", capped) : "");
  return md;
}

std::string fe_section(const CalibrationReport& r) {
  std::string md = "## 1. FE references (SC unit cell, Gmsh + CalculiX)\n\n"
                   "| path | mesh | nodes | converged to rho | solver s | mesh study | mesh uncertainty | from the FE cache |\n"
                   "|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.fe) {
    const auto& s = c.study;
    md += fmt::format("| {} | {:.4g} R | {} | {:.4f} | {:.0f} | {:.4g} R | {} at rho {:.3f} | {} |\n",
                      path_name(c.path), s.options.mesh_fraction, s.result.nodes,
                      s.result.increments.back().rho, s.result.wall_seconds, s.study_fraction,
                      pct(s.mesh_difference), s.mesh_difference_at,
                      s.result.from_cache ? "yes" : "no");
  }
  md += "\nThe mesh uncertainty is the largest |szz / szz(mesh study) - 1| above rho 0.6: the "
        "coarser mesh's difference, an estimate of the main mesh's own error (docs/physics.md, "
        "\"Calibration\").\n\n";
  for (const auto& c : r.fe) {
    if (!c.study.retry_note.empty()) md += fmt::format("- {} retried: {}\n", path_name(c.path), c.study.retry_note);
    md += fmt::format("- `{}`\n", c.command);
  }
  return md + "\n![FE curves](fe.png)\n\n";
}

std::string fit_section(const CalibrationReport& r) {
  std::string md = "## 2. Fit of the Harthong law\n\n| parameter | value | std error | 95 % interval |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.fit.names.size(); ++i) {
    const bool fixed = r.fit.fixed[i], ident = r.fit.identifiable[i];
    md += fmt::format("| {} | {:.5g} | {} | {} |\n", r.fit.names[i], r.fit.x[i],
                      fixed ? "fixed" : ident ? fmt::format("{:.3g}", r.fit.std_error[i]) : "not identifiable",
                      fixed || !ident ? "-" : fmt::format("[{:.5g}, {:.5g}]", r.fit.ci_low[i], r.fit.ci_high[i]));
  }
  md += fmt::format("\n`{}`\n\n```\n{}```\n\n![fit](fit.png)\n\n", r.fit_command,
                    fit::summary_text(r.fit, r.fit_options, r.references));
  md += "### How far to trust it\n\nThe fitted law's relative stress error against each FE curve per "
        "density band; the tolerance is the larger of --tolerance and that curve's mesh uncertainty.\n\n"
        "| path | band | points | rms | max | tolerance | within |\n|---|---|---|---|---|---|---|\n";
  for (const auto& t : r.trust)
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", t.path, t.band, t.count, pct(t.rms),
                      pct(t.max), pct(t.tolerance), t.within() ? "yes" : "**no**");
  if (r.fit_options.lateral_weight == 0)
    md += "\nThe lateral rows (die) are reported, not fitted (--lateral-weight 0): no pairwise law "
          "loads the lateral faces of the SC die cell.\n";
  return md + "\n";
}

std::string lattice_section(const CalibrationReport& r) {
  std::string md = "## 3. Unit-cell check: BCC and FCC lattices in the DEM\n\nA periodic lattice block "
                   "compacted isostatically by the DEM with the fitted law, against the exact unit cell "
                   "of the same lattice (the DEM reads rho from its Voronoi cells, the unit cell from "
                   "its own). A lattice of frictionless spheres is held by its symmetry alone: while "
                   "it holds they agree within 0.5 %; a deviation above about 1 % means the lattice "
                   "rearranged (round-off grown into a buckling; BCC does so near full density), not "
                   "that the law differs.\n\n"
                   "| lattice | spheres | steps | final rho | max |szz_DEM / szz_unitcell - 1| |\n|---|---|---|---|---|\n";
  for (const auto& l : r.lattices)
    md += l.spheres ? fmt::format("| {} | {} | {} | {:.3f} | {} |\n", l.lattice, l.spheres, l.steps,
                                  l.final_density, pct(l.max_deviation))
                    : fmt::format("| {} | - | - | - | not run: its touching density is above the "
                                  "calibrated range (rho {:.3f}) |\n", l.lattice, r.options.dem_rho_max);
  return md + "\nThe same check for SC, BCC and FCC: `densa validate` section 3.\n\n";
}

std::string dem_section(const CalibrationReport& r) {
  const auto& opt = r.options;
  std::string md = fmt::format(
      "## 4. DEM check: random packings with the fitted law\n\n{} spheres (R = {} mm, {} mm box, "
      "six walls), {} seed(s) per path, to rho {:.3f}, strain {} per step. Axial wall stress [MPa] "
      "against the FE unit cell: a random packing is not the SC lattice the law was fitted on, so "
      "they differ by its coordination; the comparison of three laws is `densa validate`'s.\n\n| path | source |",
      opt.count, opt.radius_mm, opt.box_mm, opt.seeds, opt.dem_rho_max, opt.strain_per_step);
  for (double d : r.densities) md += fmt::format(" rho {} |", d);
  md += " steps | s |\n|---|---|";
  for (std::size_t k = 0; k < r.densities.size() + 2; ++k) md += "---|";
  md += "\n";
  for (int p = 0; p < 2; ++p) {
    const std::string path = p == 0 ? "isostatic" : "die";
    md += fmt::format("| {} | FE unit cell |", path);
    for (double v : r.fe_szz_at[p]) md += fmt::format(" {} |", num(v));
    md += " | |\n";
    for (const auto& d : r.dem) {
      if (d.path != path) continue;
      md += fmt::format("| {} | DEM seed {} |", path, d.seed);
      for (double v : d.szz_at) md += fmt::format(" {} |", num(v));
      md += fmt::format(" {} | {:.1f}{} |\n", d.steps, d.seconds, d.reused ? " (reused)" : "");
    }
  }
  md += "\n![DEM](dem.png)\n\n";
  for (const auto& d : r.dem) md += fmt::format("- `{}`\n", d.command);
  return md + "\n";
}

// An FE run's axial stress [MPa] against density, where it is positive (the plots are log).
io::PlotSeries fe_series(std::string title, const unitcell::fe::FeResult& run, std::string style) {
  io::PlotSeries s{std::move(title), {}, {}, std::move(style)};
  for (const auto& q : run.increments)
    if (q.szz > 0) {
      s.x.push_back(q.rho);
      s.y.push_back(q.szz * 1e-6);
    }
  return s;
}

void write_plots(const CalibrationReport& r) {
  const auto& out = r.options.out;
  io::PlotSpec fe{fmt::format("FE unit cell, {}: szz, main mesh and mesh study", r.options.name),
                  "relative density", "stress [MPa]", true, {}};
  for (const auto& c : r.fe) {
    fe.series.push_back(fe_series(fmt::format("{} {:.3g} R", path_name(c.path), c.study.options.mesh_fraction),
                                  c.study.result, "lines lw 2"));
    if (c.study.coarse)
      fe.series.push_back(fe_series(fmt::format("{} {:.3g} R", path_name(c.path), c.study.study_fraction),
                                    *c.study.coarse, "lines lw 1 dt 2"));
  }
  io::plot((fs::path(out) / "fe.png").string(), fe);
  io::PlotSpec dem{fmt::format("DEM check, {}: axial wall stress with the fitted law", r.options.name),
                   "relative density", "stress [MPa]", true, {}};
  for (const auto& c : r.fe)
    dem.series.push_back(fe_series(fmt::format("FE {}", path_name(c.path)), c.study.result, "lines lw 3"));
  for (const auto& d : r.dem) {
    io::PlotSeries s{fmt::format("DEM {} seed {}", d.path, d.seed), {}, {}, "lines lw 1"};
    for (std::size_t i = 0; i < d.curve.rho.size(); ++i)
      if (d.curve.szz_wall[i] > 0 && d.curve.rho[i] >= 0.5) {  // below: the loose start's noise
        s.x.push_back(d.curve.rho[i]);
        s.y.push_back(d.curve.szz_wall[i]);
      }
    dem.series.push_back(std::move(s));
  }
  io::plot((fs::path(out) / "dem.png").string(), dem);
}

}  // namespace

void write_report(const CalibrationReport& r) {
  write_plots(r);
  const auto& m = r.options.material;
  std::string md = fmt::format("# Densa calibration report: {}\n\n", r.options.name);
  for (const auto& [k, v] : r.provenance) md += fmt::format("- {}: `{}`\n", k, v);
  md += fmt::format("- material: sigma0 = {} MPa, m = {}, E = {} GPa, nu = {}, density = {} kg/m^3 ({})\n\n",
                    m.sigma0 * 1e-6, m.m, m.young * 1e-9, m.poisson, m.density, m.source);
  md += verdict(r);
  md += fmt::format("The coefficients: `{}`, and in `{}` as [{}.harthong], which every command reads: "
                    "`{}`.\n\n",
                    r.coeffs_file, r.materials_file, r.options.name, r.materials_command);
  md += fe_section(r) + fit_section(r) + lattice_section(r) + dem_section(r);
  md += "## Stages\n\n| stage | s | |\n|---|---|---|\n";
  for (const auto& s : r.stages)
    md += fmt::format("| {} | {:.1f} | {} |\n", s.stage, s.seconds, s.reused ? "reused" : "");
  md += fmt::format("| total | {:.1f} | |\n", r.total_seconds);
  io::write_text_atomic((fs::path(r.options.out) / "report.md").string(), md);
}

}  // namespace densa::apps::calibrate
