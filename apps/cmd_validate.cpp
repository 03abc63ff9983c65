// densa validate: the command line of the validation pipeline (apps/validate/): parses the
// options, runs the pipeline, renders its report into the --out folder.
#include <cstdio>
#include <filesystem>

#include "apps/commands.hpp"
#include "apps/common_options.hpp"
#include "apps/validate/pipeline.hpp"
#include "apps/validate/render.hpp"
#include "dem/io/curve_file.hpp"

namespace densa::apps {
namespace {

struct ValidateArgs {
  MaterialArgs material;
  validate::ValidationOptions opt;  // everything but the material
};

void run(const ValidateArgs& a, const Context& ctx) {
  auto opt = a.opt;
  opt.material = resolve_material(a.material);
  opt.reference_material = a.material.name;
  opt.command_line = ctx.command_line;
  const auto report = validate::run_validation(opt);
  validate::write_outputs(report);
  const auto md = (std::filesystem::path(opt.out) / "report.md").string();
  io::write_text_atomic(md, validate::render_markdown(report));
  std::fprintf(stderr, "densa validate: report -> %s\n", md.c_str());
}

}  // namespace

void register_validate(CLI::App& app, const Context& ctx) {
  auto* cmd = app.add_subcommand("validate", fit_command_summary("validate"));
  auto a = std::make_shared<ValidateArgs>();
  auto& o = a->opt;
  add_material_options(cmd, a->material);
  cmd->add_option("--data", o.data,
                  "Reference curves, chosen by their metadata (material, lattice sc, path "
                  "isostatic and die; default: datasets/fe/MATERIAL_sc_{isostatic,die}.csv)");
  cmd->add_option("--seeds", o.seeds, "Random packings per case")->capture_default_str();
  cmd->add_option("--count", o.count, "Spheres per packing")->capture_default_str();
  cmd->add_option("--radius-mm", o.radius_mm, "Sphere radius [mm]")->capture_default_str();
  cmd->add_option("--box-mm", o.box_mm, "Cubic box edge [mm]")->capture_default_str();
  cmd->add_option("--rho-max", o.rho_max, "Final density")->capture_default_str();
  cmd->add_flag("--volume-conserving", o.volume_conserving,
                "Fit and run the Harthong law with volume-conserving particles (lateral stress "
                "fitted, surface fraction fitted)");
  cmd->add_option("--large", o.large, "Also a periodic isostatic packing of this many spheres (e.g. 4000)")
      ->capture_default_str();
  cmd->add_option("--friction", o.friction, "Press cycles: Coulomb friction between particles")->capture_default_str();
  cmd->add_option("--wall-friction", o.wall_friction, "Press cycles: die-wall friction (also run without)")
      ->capture_default_str();
  cmd->add_option("--strain-per-step", o.strain_per_step, "DEM log strain per step")->capture_default_str();
  cmd->add_option("--out", o.out, "Report folder")->capture_default_str();
  cmd->callback([a, &ctx] { run(*a, ctx); });
}

}  // namespace densa::apps
