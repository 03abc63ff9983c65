// densa validate: the whole pipeline for one material, side by side in one report.
//   FE unit-cell references -> per-material fit -> unit cell with Storåkers, the published and
//   the fitted Harthong law -> DEM compactions of random packings (several seeds, isostatic and
//   closed die) and of a lattice packing -> report.md with plots and CSVs.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "apps/commands.hpp"
#include "apps/common_options.hpp"
#include "dem/engine.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/material_db.hpp"
#include "dem/io/packing_file.hpp"
#include "dem/io/plot.hpp"
#include "fit/fit.hpp"
#include "fit/report.hpp"
#include "unitcell/unit_cell.hpp"

namespace densa::app {
namespace fs = std::filesystem;
namespace {

struct ValidateArgs {
  MaterialArgs material;
  std::vector<std::string> data;  // default: datasets/fe/<material>_sc_{isostatic,die}.csv
  int seeds = 3;
  int count = 32;
  double radius_mm = 0.15;
  double box_mm = 1.0;
  int large = 0;  // > 0: also an isostatic periodic packing of this many spheres
  double rho_max = 0.95;
  double strain_per_step = 2e-6;
  std::string out = "out/validate";
};

struct LawCase {
  std::string name;
  LawOptions law;
};

std::string cell(double v) { return std::isfinite(v) ? fmt::format("{:.2f}", v) : "-"; }

void run(const ValidateArgs& a, const Context& ctx) {
  const auto t_start = std::chrono::steady_clock::now();
  const Material mat = resolve_material(a.material);
  fs::create_directories(a.out);
  const io::Meta prov = io::provenance("densa validate", ctx.command_line);
  std::string md = fmt::format("# Densa validation report: {}\n\n", mat.name);
  for (const auto& [k, v] : prov) md += fmt::format("- {}: `{}`\n", k, v);
  md += fmt::format("- material: sigma0 = {} MPa, m = {}, E = {} GPa, nu = {} ({})\n\n",
                    mat.sigma0 * 1e-6, mat.m, mat.young * 1e-9, mat.poisson, mat.source);

  // 1. References and fit.
  std::vector<std::string> data = a.data;
  if (data.empty())
    for (const char* p : {"isostatic", "die"})
      data.push_back(fmt::format("{}/fe/{}_sc_{}.csv", fs::path(io::default_materials_path()).parent_path().string(), a.material.name, p));
  std::vector<fit::ReferenceCurve> refs;
  for (const auto& f : data) refs.push_back(fit::read_reference_curve(f));
  std::fprintf(stderr, "densa validate: fitting the Harthong law on %zu reference curves\n", refs.size());
  fit::FitOptions fo;
  fo.multistart = 4;
  const auto fitted = fit::fit(refs, fo);
  const std::string coeffs = (fs::path(a.out) / "coeffs.json").string();
  io::write_text_atomic(coeffs, fit::coeffs_json(fitted, fo, refs, prov));
  fit::plot_fit((fs::path(a.out) / "fit.png").string(), fitted, fo, refs);
  md += "## 1. Fit of the Harthong law on the FE unit cell\n\n```\n" +
        fit::summary_text(fitted, fo, refs) + "```\n\n![fit](fit.png)\n\n";

  std::vector<LawCase> cases(3);
  cases[0].name = "storakers";
  cases[0].law.kind = laws::kind_of<laws::Storakers>;
  cases[1].name = "harthong-published";
  cases[2].name = "harthong-fitted";
  cases[2].law.coeffs = fit::coeffs_from_parameters(fitted.mode, fitted.x.data(), mat.m);
  cases[2].law.coeffs_source = "file " + coeffs;

  // 2. DEM on random packings: several seeds, both paths, three laws.
  md += fmt::format("## 2. DEM: {} spheres, R = {} mm, {} mm box, six walls, {} seeds\n\n",
                    a.count, a.radius_mm, a.box_mm, a.seeds);
  md += "Axial stress szz [MPa] (wall stress of the moving z walls), mean over seeds (min-max); "
        "FE: the unit-cell reference at the same density (a different, ordered structure).\n\n";
  for (const char* path : {"isostatic", "die"}) {
    const auto& ref = refs[std::string(path) == "isostatic" ? 0 : std::min<std::size_t>(1, refs.size() - 1)];
    io::PlotSpec spec{fmt::format("{}: {} {} spheres, DEM against FE unit cell", mat.name, path, a.count),
                      "relative density", "axial stress szz [MPa]", false, {}};
    std::vector<double> ref_mpa;
    for (double s : ref.szz) ref_mpa.push_back(s * 1e-6);
    spec.series.push_back({"FE unit cell (SC)", ref.rho, ref_mpa, "points pt 7 ps 0.6"});
    const std::vector<double> at{0.7, 0.8, 0.85, 0.9, 0.95};
    md += fmt::format("### {}\n\n| law |", path);
    for (double r : at) md += fmt::format(" rho {} |", r);
    md += " steps | s |\n|---|";
    for (std::size_t k = 0; k < at.size(); ++k) md += "---|";
    md += "---|---|\n| FE unit cell |";
    for (double r : at) md += " " + cell(interpolate(ref.rho, ref_mpa, r)) + " |";
    md += " | |\n";
    for (const auto& lc : cases) {
      std::vector<std::vector<double>> values(at.size());
      long steps = 0;
      double seconds = 0;
      for (int seed = 1; seed <= a.seeds; ++seed) {
        dem::PackOptions po;
        po.count = a.count;
        po.radius = a.radius_mm * 1e-3;
        po.box = Eigen::Vector3d::Constant(a.box_mm * 1e-3);
        po.seed = static_cast<unsigned>(seed);
        const auto packing = dem::random_packing(po);
        const std::string pf = (fs::path(a.out) / fmt::format("packing_{}_seed{}.txt", a.count, seed)).string();
        if (!fs::exists(pf)) io::write_packing_file(pf, packing, prov);
        dem::CompactionOptions o;
        o.loading = std::string(path) == "isostatic" ? PathKind::isostatic : PathKind::die;
        o.rho_max = a.rho_max;
        o.strain_per_step = a.strain_per_step;
        o.progress_seconds = 0;
        const auto r = dem::run_compaction(packing, mat, lc.law, o);
        steps += r.steps;
        seconds += r.wall_seconds;
        io::CurveFile f;
        f.meta = prov;
        for (auto& kv : lc.law.describe(mat)) f.meta.push_back(kv);
        f.meta.emplace_back("packing", pf);
        f.meta.emplace_back("seed", std::to_string(seed));
        f.meta.emplace_back("path", path);
        f.columns = {"rho", "szz_wall_MPa", "szz_MPa", "p_MPa", "coordination", "inertial_number"};
        std::vector<double> rho, szz;
        for (const auto& m : r.curve) {
          const double wall = 0.5 * (m.wall_stress[4] + m.wall_stress[5]) * 1e-6;
          f.rows.push_back({m.density, wall, m.love_weber[2] * 1e-6,
                            (m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3e6,
                            m.coordination, m.inertial_number});
          rho.push_back(m.density);
          szz.push_back(wall);
        }
        io::write_curve_file((fs::path(a.out) / fmt::format("dem_{}_{}_seed{}.csv", path, lc.name, seed)).string(), f);
        for (std::size_t k = 0; k < at.size(); ++k) values[k].push_back(interpolate(rho, szz, at[k]));
        spec.series.push_back({seed == 1 ? lc.name : "", rho, szz,
                               fmt::format("lines lw {} lc {}", seed == 1 ? 2 : 1,
                                           lc.name == "storakers" ? 1 : lc.name == "harthong-published" ? 2 : 3)});
        std::fprintf(stderr, "densa validate: %s %s seed %d: %ld steps, %.1f s\n", path, lc.name.c_str(),
                     seed, r.steps, r.wall_seconds);
      }
      md += "| " + lc.name + " |";
      for (const auto& v : values) {
        double sum = 0, lo = INFINITY, hi = -INFINITY;
        int n = 0;
        for (double x : v)
          if (std::isfinite(x)) {
            sum += x;
            lo = std::min(lo, x);
            hi = std::max(hi, x);
            ++n;
          }
        md += n ? fmt::format(" {:.2f} ({:.2f}-{:.2f}) |", sum / n, lo, hi) : " - |";
      }
      md += fmt::format(" {} | {:.1f} |\n", steps / a.seeds, seconds);
    }
    const std::string png = fmt::format("dem_{}.png", path);
    io::plot((fs::path(a.out) / png).string(), spec);
    md += fmt::format("\n![{}]({})\n\n", path, png);
  }

  // 3. A lattice packing against the exact unit cell.
  md += "## 3. Lattice packings against the exact unit cell (fitted law, periodic, isostatic)\n\n"
        "| lattice | spheres | steps | max deviation of szz from the unit cell | up to rho |\n"
        "|---|---|---|---|---|\n";
  for (unitcell::Lattice lat : {unitcell::Lattice::sc, unitcell::Lattice::bcc, unitcell::Lattice::fcc}) {
    const auto& info = unitcell::lattice_info(lat);
    const double r = a.radius_mm * 1e-3, edge = info.edge_over_radius * r;
    const int cells = lat == unitcell::Lattice::sc ? 3 : 2;
    // Conventional cubic cells with the lattice's basis (half-integer offsets in units of edge).
    std::vector<Eigen::Vector3d> basis{{0, 0, 0}};
    if (lat == unitcell::Lattice::bcc) basis.push_back({0.5, 0.5, 0.5});
    if (lat == unitcell::Lattice::fcc) basis.insert(basis.end(), {{0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}});
    dem::Packing p;
    for (int i = 0; i < cells; ++i)
      for (int j = 0; j < cells; ++j)
        for (int k = 0; k < cells; ++k)
          for (const auto& b : basis) {
            p.centres.push_back(edge * (Eigen::Vector3d(i + 0.25, j + 0.25, k + 0.25) + b));
            p.radii.push_back(r);
          }
    p.hi = Eigen::Vector3d::Constant(cells * edge);
    p.periodic = {true, true, true};
    dem::CompactionOptions o;
    o.rho_max = a.rho_max;
    o.strain_per_step = 2e-5;
    o.progress_seconds = 0;
    const auto res = dem::run_compaction(p, mat, cases[2].law, o);
    std::vector<double> densities;
    for (std::size_t i = 1; i < res.curve.size(); ++i) densities.push_back(res.curve[i].density);
    const auto path = unitcell::path_through_densities("isostatic", {-1, -1, -1},
                                                       info.touching_density(), densities);
    unitcell::UnitCellOptions uo;
    uo.radius = r;
    uo.lattice = lat;
    const auto uc = unitcell::compact<double>(uo, path, make_law_model(cases[2].law, mat));
    double worst = 0;
    for (std::size_t i = 2; i < res.curve.size(); ++i)
      worst = std::max(worst, std::abs(res.curve[i].love_weber[2] / uc.points[i].stress[2] - 1));
    md += fmt::format("| {} | {} | {} | {:.3f} % | {:.3f} |\n", info.name, p.centres.size(), res.steps,
                      100 * worst, res.curve.back().density);
  }
  md += "\nA lattice of frictionless spheres is held only by its symmetry: a simple-cubic one has "
        "no shear stiffness at all, and round-off grows into a buckling (seen near rho 0.77), "
        "after which the DEM leaves the unit cell; a deviation above about 1 % means the lattice "
        "rearranged, not that the contact law differs. The one-sphere and 2x2x2 cells, where "
        "symmetry holds, match the unit cell within 0.5 % in the test suite.\n\n";
  if (a.large > 0) {
    md += fmt::format("## 3b. {} spheres, periodic, isostatic, seed 1\n\n| law | rho 0.8 | rho 0.85 | "
                      "rho 0.9 | rho 0.95 | steps | s |\n|---|---|---|---|---|---|---|\n",
                      a.large);
    dem::PackOptions po;
    po.count = a.large;
    po.radius = a.radius_mm * 1e-3;
    po.density = 0.45;
    po.periodic = {true, true, true};
    const auto packing = dem::random_packing(po);
    io::PlotSpec spec{fmt::format("{}: {} periodic spheres, isostatic", mat.name, a.large), "relative density",
                      "mean stress p [MPa]", false, {}};
    for (const auto& lc : cases) {
      dem::CompactionOptions o;
      o.rho_max = a.rho_max;
      o.strain_per_step = 1e-5;
      o.threads = 2;
      o.progress_seconds = 30;
      const auto r = dem::run_compaction(packing, mat, lc.law, o);
      std::vector<double> rho, p;
      for (const auto& m : r.curve) {
        rho.push_back(m.density);
        p.push_back((m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3e6);
      }
      spec.series.push_back({lc.name, rho, p, "lines lw 2"});
      md += "| " + lc.name + " |";
      for (double at : {0.8, 0.85, 0.9, 0.95}) md += " " + cell(interpolate(rho, p, at)) + " |";
      md += fmt::format(" {} | {:.0f} |\n", r.steps, r.wall_seconds);
      std::fprintf(stderr, "densa validate: %d spheres %s: %.0f s\n", a.large, lc.name.c_str(), r.wall_seconds);
    }
    io::plot((fs::path(a.out) / "dem_large.png").string(), spec);
    md += "\n![large](dem_large.png)\n\n";
  }
  md += "## 4. Known limits\n\n- In closed die no pairwise law loads the lateral faces of the cubic "
        "cell (the FE sphere does); in random packings lateral stress comes from contact "
        "orientation only.\n- Strain-controlled isostatic loading of 32 random spheres gives "
        "axis stresses that differ by the packing's fabric.\n\n";
  md += fmt::format("Total wall time {:.0f} s.\n",
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
  io::write_text_atomic((fs::path(a.out) / "report.md").string(), md);
  std::fprintf(stderr, "densa validate: report -> %s/report.md\n", a.out.c_str());
}

}  // namespace

void register_validate(CLI::App& app, const Context& ctx) {
  auto* cmd = app.add_subcommand("validate", "Fit on FE references, then DEM with three laws: one report");
  auto a = std::make_shared<ValidateArgs>();
  add_material_options(cmd, a->material);
  cmd->add_option("--data", a->data, "Reference curves (default: datasets/fe/MATERIAL_sc_{isostatic,die}.csv)");
  cmd->add_option("--seeds", a->seeds, "Random packings per case")->capture_default_str();
  cmd->add_option("--count", a->count, "Spheres per packing")->capture_default_str();
  cmd->add_option("--radius-mm", a->radius_mm, "Sphere radius [mm]")->capture_default_str();
  cmd->add_option("--box-mm", a->box_mm, "Cubic box edge [mm]")->capture_default_str();
  cmd->add_option("--rho-max", a->rho_max, "Final density")->capture_default_str();
  cmd->add_option("--large", a->large, "Also a periodic isostatic packing of this many spheres (e.g. 4000)")
      ->capture_default_str();
  cmd->add_option("--strain-per-step", a->strain_per_step, "DEM log strain per step")->capture_default_str();
  cmd->add_option("--out", a->out, "Report folder")->capture_default_str();
  cmd->callback([a, &ctx] { run(*a, ctx); });
}

}  // namespace densa::app
