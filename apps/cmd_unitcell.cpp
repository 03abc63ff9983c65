// densa unitcell: one sphere in a periodic lattice cell compacted along a strain path.
#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/common_options.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/plot.hpp"
#include "unitcell/curve_table.hpp"
#include "unitcell/unit_cell.hpp"

namespace densa::apps {
namespace {

struct UnitcellArgs {
  MaterialArgs material;
  LawArgs law;
  std::string lattice = "sc";
  std::string path = "isostatic";
  std::string strain = "-1,-1,-1";
  double rho_max = 0.95;
  int points = 200;
  double radius_mm = 0.15;
  double rel_tol = 1e-10;
  std::string out;
  std::string plot;
};

Eigen::Vector3d parse_direction(const std::string& s) {
  Eigen::Vector3d d;
  std::istringstream in(s);
  char c1 = 0, c2 = 0;
  if (!(in >> d.x() >> c1 >> d.y() >> c2 >> d.z()) || c1 != ',' || c2 != ',' || !in.eof())
    throw InputError(fmt::format("--strain '{}' must be three numbers 'dx,dy,dz'", s));
  return d;
}

void run(const UnitcellArgs& a, const Context& ctx) {
  const Material mat = resolve_material(a.material);
  const LawOptions law = resolve_law(a.law, &a.material);
  const auto lattice = parse_name(unitcell::kLatticeNames, a.lattice, "--lattice");
  const auto kind = parse_name(kPathNames, a.path, "--path");
  unitcell::UnitCellOptions opt;
  opt.lattice = lattice;
  opt.radius = a.radius_mm * 1e-3;
  opt.rel_tol = a.rel_tol;
  opt.volume_conserving = law.volume_conserving;
  opt.surface_fraction = law.surface_fraction;
  opt.validate();
  const double rho_start = unitcell::lattice_info(lattice).touching_density();
  if (a.points < 1) throw InputError(fmt::format("--points = {} must be >= 1", a.points));
  const auto path = unitcell::monotone_path(kind, rho_start, a.rho_max, a.points,
                                            parse_direction(a.strain));

  const auto t0 = std::chrono::steady_clock::now();
  const auto curve = unitcell::compact<double>(opt, path, make_law_model(law, mat));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  io::CurveFile f = unitcell::to_curve_file(curve);
  f.meta = io::provenance("densa unitcell", ctx.command_line);
  for (auto& kv : law.describe(mat)) f.meta.push_back(kv);
  for (auto& kv : material_meta(mat)) f.meta.push_back(kv);
  f.meta.emplace_back("lattice", std::string(unitcell::lattice_info(lattice).name));
  f.meta.emplace_back("path", path.name);
  f.meta.emplace_back("rho_start", fmt::format("{:.8f}", rho_start));
  f.meta.emplace_back("radius_mm", fmt::format("{}", a.radius_mm));
  f.meta.emplace_back("seed", "none (deterministic)");
  f.meta.emplace_back("stress_convention", "compression positive; Love-Weber stress of the cell");
  f.meta.emplace_back("h_reported", curve.h_per_overlap == 0.5 ? "delta/2" : "delta");
  if (curve.rho_capped)
    f.meta.emplace_back("warning", fmt::format("rho reached the Harthong guard rho_cap = {}",
                                               law.rho_cap));
  io::write_curve_file(a.out, f);
  std::fprintf(stderr, "densa unitcell: %s %s %s, %zu points to rho %.4f in %.2f ms -> %s\n",
               mat.name.c_str(), std::string(laws::law_info(law.kind).name).c_str(),
               path.name.c_str(), curve.points.size(), curve.points.back().rho, ms, a.out.c_str());
  if (curve.rho_capped)
    std::fprintf(stderr, "densa unitcell: warning: rho reached rho_cap = %g\n", law.rho_cap);

  if (!a.plot.empty()) {
    io::PlotSpec spec{fmt::format("{} unit cell, {}, {} law ({})", path.name, mat.name,
                                  laws::law_info(law.kind).name, a.lattice),
                      "relative density", "stress [MPa] (compression positive)", false, {}};
    const auto rho = f.column("rho");
    for (const char* c : {"sxx_MPa", "syy_MPa", "szz_MPa", "p_MPa"})
      spec.series.push_back({c, rho, f.column(c), std::string(c) == "p_MPa" ? "lines lw 2 dt 2" : "lines lw 2"});
    if (io::plot(a.plot, spec)) std::fprintf(stderr, "densa unitcell: plot -> %s\n", a.plot.c_str());
  }
}

}  // namespace

void register_unitcell(CLI::App& app, const Context& ctx) {
  auto* cmd = app.add_subcommand(
      "unitcell", "Compact one sphere in a periodic SC/BCC/FCC cell (exact, no time integration)");
  auto a = std::make_shared<UnitcellArgs>();
  add_material_options(cmd, a->material);
  add_law_options(cmd, a->law);
  cmd->add_option("--lattice", a->lattice, "Lattice: " + unitcell::lattice_names())->capture_default_str();
  cmd->add_option("--path", a->path, "Strain path: " + unitcell::path_names())->capture_default_str();
  cmd->add_option("--strain", a->strain,
                  "Custom path direction 'dx,dy,dz': L_i ~ exp(d_i t); must compress (sum < 0)")
      ->capture_default_str();
  cmd->add_option("--rho-max", a->rho_max, "Final relative density, in (touching density, 1)")
      ->capture_default_str();
  cmd->add_option("--points", a->points, "Output points")->capture_default_str();
  cmd->add_option("--radius-mm", a->radius_mm, "Sphere radius [mm]")->capture_default_str();
  cmd->add_option("--rel-tol", a->rel_tol, "Quadrature tolerance of the incremental law")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Output curve CSV")->required();
  cmd->add_option("--plot", a->plot, "Also write a PNG plot of stress against density");
  cmd->callback([a, &ctx] { run(*a, ctx); });
}

}  // namespace densa::apps
