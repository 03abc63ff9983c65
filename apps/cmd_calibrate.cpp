// densa calibrate: a material to a validated coefficient set in one command (apps/calibrate/).
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <thread>

#include "apps/calibrate/calibrate.hpp"
#include "apps/commands.hpp"
#include "apps/common_options.hpp"

namespace densa::apps {
namespace {

struct CalibrateArgs {
  MaterialArgs material;
  calibrate::CalibrateOptions opt;  // everything but the material and the mesh sizes
  std::string mesh_size = "R/6", mesh_study = "R/4";
};

void run(const CalibrateArgs& a, const Context& ctx) {
  auto opt = a.opt;
  opt.material = resolve_material(a.material);
  if (opt.name.empty()) {
    // resolve_material renames a named material that an option changed.
    if (opt.material.name != a.material.name)
      throw InputError(fmt::format("calibrate: --name NAME is needed for '{}' modified on the command "
                                   "line (the name it gets in the materials file)", a.material.name));
    opt.name = a.material.name;
  }
  opt.mesh_fraction = parse_mesh_size(a.mesh_size, "--mesh-size");
  opt.study_fraction = parse_mesh_size(a.mesh_study, "--mesh-study");
  opt.command_line = ctx.command_line;
  const auto report = calibrate::run_calibration(opt);
  calibrate::write_report(report);
  std::fprintf(stderr, "densa calibrate: %.0f s; report -> %s\n", report.total_seconds,
               (std::filesystem::path(opt.out) / "report.md").c_str());
}

}  // namespace

void register_calibrate(CLI::App& app, const Context& ctx) {
  auto* cmd = app.add_subcommand("calibrate", fit_command_summary("calibrate"));
  auto a = std::make_shared<CalibrateArgs>();
  auto& o = a->opt;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  o.jobs = std::min(2, cores);
  o.threads = std::max(1, cores / o.jobs);
  add_material_options(cmd, a->material);
  cmd->add_option("--name", o.name, "The material's name in the materials file written (default: "
                                    "--material; needed for custom or modified materials)");
  cmd->add_option("--materials-out", o.materials_out,
                  "Materials file the material and its coefficients are added to (default: "
                  "OUT/materials.toml); read back with --materials FILE --material NAME");
  cmd->add_option("--out", o.out, "Report folder")->capture_default_str();
  cmd->add_option("--fe-rho-max", o.fe_rho_max, "FE target density, in (0.6, 0.995)")->capture_default_str();
  cmd->add_option("--mesh-size", a->mesh_size, "FE element size: R/N or a fraction of R")->capture_default_str();
  cmd->add_option("--mesh-study", a->mesh_study, "The coarser size whose difference is the FE "
                                                 "uncertainty")->capture_default_str();
  cmd->add_option("--max-increment", o.max_increment, "FE largest increment (0: 0.02 isostatic, 0.005 die)")
      ->capture_default_str();
  cmd->add_option("--retries", o.retries, "FE retries with 4x smaller increments")->capture_default_str();
  cmd->add_option("--jobs", o.jobs, "FE runs at once: 1, or from 2 the two paths side by side (each "
                                  "path's runs in turn)")->capture_default_str();
  cmd->add_option("--threads", o.threads, "CalculiX threads per FE run")->capture_default_str();
  cmd->add_option("--work-dir", o.work_dir, "FE cache folder (shared with densa fe-reference)")
      ->capture_default_str();
  cmd->add_option("--axial-weight", o.axial_weight, "Fit weight of the axial stress")->capture_default_str();
  cmd->add_option("--lateral-weight", o.lateral_weight, "Fit weight of the die's lateral stress")
      ->capture_default_str();
  cmd->add_flag("--volume-conserving", o.volume_conserving,
                "Fit and check with volume-conserving particles (surface fraction fitted)");
  cmd->add_option("--multistart", o.multistart, "Fit: Ceres random restarts")->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of the fit's restarts and of the first packing")->capture_default_str();
  cmd->add_option("--seeds", o.seeds, "DEM check: random packings per path")->capture_default_str();
  cmd->add_option("--count", o.count, "DEM check: spheres per packing")->capture_default_str();
  cmd->add_option("--dem-rho-max", o.dem_rho_max, "DEM check: final density (capped at the FE's reach)")
      ->capture_default_str();
  cmd->add_option("--strain-per-step", o.strain_per_step, "DEM check: log strain per step")->capture_default_str();
  cmd->add_option("--tolerance", o.tolerance, "Accepted relative stress error of the law")->capture_default_str();
  cmd->callback([a, &ctx] { run(*a, ctx); });
}

}  // namespace densa::apps
