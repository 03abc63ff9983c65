#include "apps/validate/render.hpp"

#include "apps/validate/pipeline.hpp"

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <type_traits>
#include <fmt/format.h>

#include "dem/io/curve_file.hpp"
#include "dem/io/plot.hpp"
#include "fit/report.hpp"

namespace densa::apps::validate {
namespace fs = std::filesystem;
namespace {

std::string cell(double v) { return std::isfinite(v) ? fmt::format("{:.2f}", v) : "-"; }

std::string cell(const Spread& s, int digits = 2) {
  return s.n ? fmt::format(" {0:.{3}f} ({1:.{3}f}-{2:.{3}f}) |", s.mean, s.min, s.max, digits) : " - |";
}

std::string header(const ValidationReport& r) {
  const auto& mat = r.material;
  std::string md = fmt::format("# Densa validation report: {}\n\n", mat.name);
  for (const auto& [k, v] : r.provenance) md += fmt::format("- {}: `{}`\n", k, v);
  md += fmt::format("- material: sigma0 = {} MPa, m = {}, E = {} GPa, nu = {} ({})\n\n",
                    mat.sigma0 * 1e-6, mat.m, mat.young * 1e-9, mat.poisson, mat.source);
  md += "## 1. Fit of the Harthong law on the FE unit cell\n\n```\n" +
        fit::summary_text(r.fit, r.fit_options, r.references) + "```\n\n![fit](fit.png)\n\n";
  return md;
}

// A table's head: "| law | rho 0.8 | ... |" with `extra` columns, and its rule.
std::string table_head(const std::vector<double>& at, std::initializer_list<const char*> extra) {
  std::string md = "| law |";
  for (double rho : at) md += fmt::format(" rho {} |", rho);
  for (const char* e : extra) md += fmt::format(" {} |", e);
  md += "\n|---|";
  for (std::size_t k = 0; k < at.size() + extra.size(); ++k) md += "---|";
  return md + "\n";
}

// "| name | v | v |": the FE values at the comparison densities, or a law's spreads over seeds.
template <class V>
std::string table_row(const std::string& name, const std::vector<V>& values) {
  std::string md = fmt::format("| {} |", name);
  for (const auto& v : values) {
    if constexpr (std::is_same_v<V, Spread>)
      md += cell(v);
    else
      md += fmt::format(" {} |", cell(v));
  }
  return md;
}

std::string path_table(const ValidationReport& r, const PathComparison& pc) {
  const auto& at = r.options.densities;
  std::string md = fmt::format("### {}\n\n", pc.path) + table_head(at, {"steps", "s"});
  md += table_row("FE unit cell", pc.fe_szz_at) + " | |\n";
  for (const auto& lp : pc.laws) {
    md += table_row(lp.law, lp.spread);
    const long runs = static_cast<long>(lp.seeds.size());
    md += fmt::format(" {} | {:.1f} |\n", runs ? lp.steps / runs : 0, lp.seconds);
  }
  md += fmt::format("\n![{0}](dem_{0}.png)\n\n", pc.path);
  if (pc.path != "die") return md;
  // The die's lateral stress, what sets die-wall friction and ejection: lateral / axial.
  md += "Lateral / axial stress in the die: DEM mean of the four side walls over the moving "
        "z walls (mean over seeds, min-max); FE unit cell: its lateral faces over its axial "
        "face. On the SC die cell no pairwise law on rigid spheres gives any lateral stress; "
        "in a random packing of rigid spheres it comes from the contact orientations alone, "
        "with volume-conserving particles also from the grown radii.\n\n" +
        table_head(at, {}) + table_row("FE unit cell", pc.fe_ratio_at) + "\n";
  for (const auto& lp : pc.laws) md += table_row(lp.law, lp.ratio_spread) + "\n";
  return md + "\n";
}

std::string lattice_section(const ValidationReport& r) {
  std::string md =
      "## 3. Lattice packings against the exact unit cell (fitted law, periodic, isostatic)\n\n"
      "| lattice | spheres | steps | max deviation of szz from the unit cell | up to rho |\n"
      "|---|---|---|---|---|\n";
  for (const auto& c : r.lattices)
    md += fmt::format("| {} | {} | {} | {:.3f} % | {:.3f} |\n", c.lattice, c.spheres, c.steps,
                      100 * c.max_deviation, c.final_density);
  md += "\nA lattice of frictionless spheres is held only by its symmetry: a simple-cubic one has "
        "no shear stiffness at all, and round-off grows into a buckling (seen near rho 0.77), "
        "after which the DEM leaves the unit cell; a deviation above about 1 % means the lattice "
        "rearranged, not that the contact law differs. The one-sphere and 2x2x2 cells, where "
        "symmetry holds, match the unit cell within 0.5 % in the test suite.\n\n";
  return md;
}

std::string large_section(const LargeRun& l) {
  std::string md = fmt::format("## 3b. {} spheres, periodic, isostatic, seed 1\n\n| law |", l.count);
  for (double rho : l.densities) md += fmt::format(" rho {} |", rho);
  md += " steps | s |\n|---|";
  for (std::size_t k = 0; k < l.densities.size(); ++k) md += "---|";
  md += "---|---|\n";
  for (const auto& ll : l.laws) {
    md += fmt::format("| {} |", ll.law);
    for (double v : ll.p_at) md += fmt::format(" {} |", cell(v));
    md += fmt::format(" {} | {:.0f} |\n", ll.steps, ll.seconds);
  }
  return md + "\n![large](dem_large.png)\n\n";
}

std::string press_section(const ValidationReport& r, const PressSection& ps) {
  std::string md = fmt::format(
      "## 4. The die as a press: single-action press cycles, {}, particle friction {}\n\n"
      "Each seed's packing compressed by the top punch alone to rho {}, the punch drawn back until "
      "it lets go, then the die walls released (docs/physics.md, \"Press cycle\"); mean over "
      "seeds (min-max).\n\n"
      "| die-wall friction | top punch at the peak [MPa] | bottom / top | die wall at the peak "
      "[MPa] | residual die wall [MPa] | spring-back axial [%] | radial [%] | density released | steps "
      "| s |\n|---|---|---|---|---|---|---|---|---|---|\n",
      ps.law, ps.friction, r.options.rho_max);
  for (const auto& pc : ps.cases) {
    auto col = [&](auto get, double scale, int digits = 2) {
      std::vector<double> v;
      for (const auto& c : pc.seeds) v.push_back(get(c) * scale);
      return cell(spread(v), digits);
    };
    const long runs = static_cast<long>(pc.seeds.size());
    md += fmt::format("| {} |", pc.wall_friction) +
          col([](const engine::CycleSummary& c) { return c.peak_punch_stress; }, 1e-6) +
          col([](const engine::CycleSummary& c) { return c.peak_bottom_ratio; }, 1.0, 3) +
          col([](const engine::CycleSummary& c) { return c.peak_die_stress; }, 1e-6) +
          col([](const engine::CycleSummary& c) { return c.residual_die_stress; }, 1e-6) +
          col([](const engine::CycleSummary& c) { return c.springback_axial; }, 100.0) +
          col([](const engine::CycleSummary& c) { return c.springback_radial; }, 100.0, 3) +
          col([](const engine::CycleSummary& c) { return c.final_density; }, 1.0, 4) +
          fmt::format(" {} | {:.1f} |\n", runs ? pc.steps / runs : 0, pc.seconds);
  }
  return md + "\nDie-wall friction carries part of the punch load into the die: the bottom punch "
              "sees less than the top one (the density gradient that cracks parts). The "
              "Harthong law's elastic unloading is soft in a dense packing, so its spring-back "
              "is larger than a real compact's.\n\n";
}

void write_path_outputs(const ValidationReport& r, const PathComparison& pc) {
  const auto& ref = r.references.at(pc.reference);
  io::PlotSpec spec{fmt::format("{}: {} {} spheres, DEM against FE unit cell", r.material.name,
                                pc.path, r.options.count),
                    "relative density", "axial stress szz [MPa]", false, {}};
  std::vector<double> ref_mpa;
  for (double s : ref.szz) ref_mpa.push_back(s * 1e-6);
  spec.series.push_back({"FE unit cell (SC)", ref.rho, ref_mpa, "points pt 7 ps 0.6"});
  for (std::size_t l = 0; l < pc.laws.size(); ++l) {
    const auto& lp = pc.laws[l];
    for (const auto& s : lp.seeds) {
      io::CurveFile f;
      f.meta = r.provenance;
      if (l < r.laws.size())
        for (auto& kv : r.laws[l].law.describe(r.material)) f.meta.push_back(kv);
      f.meta.emplace_back("packing", s.packing_file);
      f.meta.emplace_back("seed", std::to_string(s.seed));
      f.meta.emplace_back("path", pc.path);
      f.columns = {"rho", "szz_wall_MPa", "szz_MPa", "p_MPa", "coordination", "inertial_number",
                   "lateral_wall_MPa"};
      const auto& c = s.curve;
      for (std::size_t i = 0; i < c.rho.size(); ++i)
        f.rows.push_back({c.rho[i], c.szz_wall[i], c.szz[i], c.p[i], c.coordination[i], c.inertial_number[i],
                          c.lateral_wall[i]});
      io::write_curve_file(
          (fs::path(r.options.out) / fmt::format("dem_{}_{}_seed{}.csv", pc.path, lp.law, s.seed)).string(), f);
      // Colour per law, the first seed thicker and titled.
      spec.series.push_back({s.seed == 1 ? lp.law : "", c.rho, c.szz_wall,
                             fmt::format("lines lw {} lc {}", s.seed == 1 ? 2 : 1, l + 1)});
    }
  }
  io::plot((fs::path(r.options.out) / fmt::format("dem_{}.png", pc.path)).string(), spec);
}

}  // namespace

std::string render_markdown(const ValidationReport& r) {
  const auto& o = r.options;
  std::string md = header(r);
  md += fmt::format("## 2. DEM: {} spheres, R = {} mm, {} mm box, six walls, {} seeds\n\n", o.count,
                    o.radius_mm, o.box_mm, o.seeds);
  md += "Axial stress szz [MPa] (wall stress of the moving z walls), mean over seeds (min-max); "
        "FE: the unit-cell reference at the same density (a different, ordered structure).\n\n";
  for (const auto& pc : r.paths) md += path_table(r, pc);
  md += lattice_section(r);
  if (r.large) md += large_section(*r.large);
  if (r.press) md += press_section(r, *r.press);
  md += r.options.volume_conserving
            ? "## 5. Known limits\n\n- Volume-conserving particles grow uniformly (Arzt), with one "
              "surface fraction per material: the FE's bulge is not resolved; the random packing "
              "is another structure than the SC cell, so its lateral / axial ratio need not be the "
              "cell's.\n"
            : "## 5. Known limits\n\n- In closed die no pairwise law on rigid spheres loads the "
              "lateral faces of the cubic cell (the FE sphere does; `--volume-conserving` fits and "
              "runs the law with growing particles); in random packings lateral stress comes from "
              "contact orientation only.\n";
  md += "- Strain-controlled isostatic loading of 32 random spheres gives axis stresses that "
        "differ by the packing's fabric.\n\n";
  md += fmt::format("Total wall time {:.0f} s.\n", r.total_seconds);
  return md;
}

void write_outputs(const ValidationReport& r) {
  fs::create_directories(r.options.out);
  fit::plot_fit((fs::path(r.options.out) / "fit.png").string(), r.fit, r.fit_options, r.references);
  for (const auto& pc : r.paths) write_path_outputs(r, pc);
  if (r.large) {
    io::PlotSpec spec{fmt::format("{}: {} periodic spheres, isostatic", r.material.name, r.large->count),
                      "relative density", "mean stress p [MPa]", false, {}};
    for (const auto& ll : r.large->laws) spec.series.push_back({ll.law, ll.rho, ll.p, "lines lw 2"});
    io::plot((fs::path(r.options.out) / "dem_large.png").string(), spec);
  }
}

}  // namespace densa::apps::validate
