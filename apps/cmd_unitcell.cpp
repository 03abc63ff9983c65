// densa unitcell: one sphere in a periodic lattice cell compacted along a strain path.
#include <cstdio>
#include <fmt/format.h>

#include "apps/commands.hpp"
#include "apps/runs.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/plot.hpp"
#include "unitcell/lattice.hpp"
#include "unitcell/strain_path.hpp"

namespace densa::apps {
namespace {

struct UnitcellCli {
  UnitcellArgs args;
  std::string out;
  std::string plot;
};

void run(const UnitcellCli& cli, const Context& ctx) {
  const UnitcellArgs& a = cli.args;
  const UnitcellRun u = run_unitcell(a, io::provenance("densa unitcell", ctx.command_line));
  const Material& mat = u.material;
  const LawOptions& law = u.law;
  const io::CurveFile& f = u.curve;
  io::write_curve_file(cli.out, f);
  const auto rho = f.column("rho");
  std::fprintf(stderr, "densa unitcell: %s %s %s, %zu points to rho %.4f in %.2f ms -> %s\n",
               mat.name.c_str(), std::string(laws::law_info(law.kind).name).c_str(),
               u.path_name.c_str(), f.rows.size(), rho.back(), u.milliseconds, cli.out.c_str());
  if (u.rho_capped)
    std::fprintf(stderr, "densa unitcell: warning: rho reached rho_cap = %g\n", law.rho_cap);

  if (!cli.plot.empty()) {
    io::PlotSpec spec{fmt::format("{} unit cell, {}, {} law ({})", u.path_name, mat.name,
                                  laws::law_info(law.kind).name, a.lattice),
                      "relative density", "stress [MPa] (compression positive)", false, {}};
    for (const char* c : {"sxx_MPa", "syy_MPa", "szz_MPa", "p_MPa"})
      spec.series.push_back({c, rho, f.column(c), std::string(c) == "p_MPa" ? "lines lw 2 dt 2" : "lines lw 2"});
    if (io::plot(cli.plot, spec)) std::fprintf(stderr, "densa unitcell: plot -> %s\n", cli.plot.c_str());
  }
}

}  // namespace

void register_unitcell(CLI::App& app, const Context& ctx) {
  auto* cmd = app.add_subcommand(
      "unitcell", "Compact one sphere in a periodic SC/BCC/FCC cell (exact, no time integration)");
  auto cli = std::make_shared<UnitcellCli>();
  UnitcellArgs* a = &cli->args;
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
  cmd->add_option("--out", cli->out, "Output curve CSV")->required();
  cmd->add_option("--plot", cli->plot, "Also write a PNG plot of stress against density");
  cmd->callback([cli, &ctx] { run(*cli, ctx); });
}

}  // namespace densa::apps
