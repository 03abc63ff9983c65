// densa fe-reference: reference curves from a finite-element unit cell (Gmsh + CalculiX).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>

#include "apps/commands.hpp"
#include "apps/common_options.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/plot.hpp"
#include "unitcell/fe/fe_reference.hpp"

namespace densa::apps {
namespace {

struct FeArgs {
  MaterialArgs material;
  std::string path = "isostatic";
  double rho_max = 0.97;
  std::string mesh_size = "R/6";
  std::string contact_mesh_size;  // empty: uniform mesh
  double contact_grading = 0.0;   // x R; 0: not given (FeOptions' 0.5)
  double contact_zone = -1.0;     // x R; < 0: not given (FeOptions' 0)
  std::string mesh_study;  // a second, coarser size: its difference is the uncertainty
  std::string work_dir = "fe-work";
  int threads = 2;
  int retries = 1;
  double max_increment = 0.0;  // 0: 0.02 isostatic, 0.005 closed die (die needs small steps)
  std::string out, plot;
};

void run(const FeArgs& a, const Context& ctx) {
  unitcell::fe::FeOptions o;
  o.material = resolve_material(a.material);
  o.path = parse_name(kAxialPathNames, a.path, "--path");
  o.rho_max = a.rho_max;
  o.mesh_fraction = parse_mesh_size(a.mesh_size, "--mesh-size");
  if (!a.contact_mesh_size.empty()) {
    o.contact_mesh_fraction = parse_mesh_size(a.contact_mesh_size, "--contact-mesh-size");
    if (a.contact_grading != 0) o.contact_grading = a.contact_grading;
    if (a.contact_zone >= 0) o.contact_zone = a.contact_zone;
  } else if (a.contact_grading != 0 || a.contact_zone >= 0) {
    throw InputError("--contact-grading and --contact-zone need --contact-mesh-size (they shape a "
                     "contact-refined mesh)");
  }
  o.work_dir = a.work_dir;
  o.threads = a.threads;
  o.max_increment = a.max_increment > 0 ? a.max_increment : unitcell::fe::default_max_increment(o.path);
  o.validate();
  unitcell::fe::FeStudyOptions so;
  so.retries = a.retries;
  if (!a.mesh_study.empty()) so.study_fraction = parse_mesh_size(a.mesh_study, "--mesh-study");
  const auto study = unitcell::fe::run_fe_study(o, so);
  const auto& r = study.result;
  const io::CurveFile f =
      unitcell::fe::fe_study_curve(study, io::provenance("densa fe-reference", ctx.command_line));
  const auto checks = unitcell::fe::fe_checks(r, study.options);
  std::fprintf(stderr, "densa fe-reference: converged to rho %.4f%s in %.0f s\n",
               r.increments.back().rho, r.completed ? "" : (" (stopped: " + r.stop_reason + ")").c_str(),
               r.wall_seconds);
  std::fprintf(stderr, "densa fe-reference: check: F_FE / F_Storakers = %.3f at u/R = %.4f\n",
               checks.storakers_ratio, checks.storakers_at);
  if (o.path == PathKind::isostatic)
    std::fprintf(stderr, "densa fe-reference: check: the three face forces agree within %.2f %%\n",
                 100 * checks.face_spread);
  if (study.coarse)
    std::fprintf(stderr, "densa fe-reference: mesh uncertainty %.2f %% (at rho %.3f)\n",
                 100 * study.mesh_difference, study.mesh_difference_at);
  io::write_curve_file(a.out, f);
  std::fprintf(stderr, "densa fe-reference: %zu points -> %s\n", f.rows.size(), a.out.c_str());
  if (!a.plot.empty()) {
    io::PlotSpec spec{fmt::format("FE unit cell, {}, {}", o.material.name, a.path),
                      "relative density", "stress [MPa] (compression positive)", false, {}};
    const auto rho = f.column("rho");
    for (const char* c : {"sxx_MPa", "syy_MPa", "szz_MPa"}) spec.series.push_back({c, rho, f.column(c)});
    io::plot(a.plot, spec);
  }
}

}  // namespace

void register_fe_reference(CLI::App& app, const Context& ctx) {
  auto* cmd = app.add_subcommand("fe-reference",
                                 "Reference curves from a finite-element unit cell (Gmsh + CalculiX)");
  auto a = std::make_shared<FeArgs>();
  add_material_options(cmd, a->material);
  cmd->add_option("--path", a->path, "isostatic or die")->capture_default_str();
  cmd->add_option("--rho-max", a->rho_max, "Target density, in (pi/6, 0.995)")->capture_default_str();
  cmd->add_option("--mesh-size", a->mesh_size, "Element size: R/N or a fraction of R")->capture_default_str();
  cmd->add_option("--contact-mesh-size", a->contact_mesh_size,
                  "Element size at the three contact points, growing to --mesh-size away from "
                  "them (R/N or a fraction of R, finer than --mesh-size, coarser than R/100; the "
                  "contact penalty then uses it); default: a uniform mesh");
  cmd->add_option("--contact-zone", a->contact_zone,
                  "Distance from the contact points, x R, kept at --contact-mesh-size, in [0, 0.5] "
                  "(default 0)");
  cmd->add_option("--contact-grading", a->contact_grading,
                  "Distance beyond --contact-zone, x R, over which the graded size grows back to "
                  "--mesh-size, in [0.05, 1.5] (default 0.5)");
  cmd->add_option("--mesh-study", a->mesh_study,
                  "Also run this (coarser) size; the difference goes into the metadata");
  cmd->add_option("--work-dir", a->work_dir, "Folder for meshes, decks and solver output (cache)")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "CalculiX threads")->capture_default_str();
  cmd->add_option("--max-increment", a->max_increment, "Largest increment, fraction of the step (default 0.02 isostatic, 0.005 die)")
      ->capture_default_str();
  cmd->add_option("--retries", a->retries, "Retries with 4x smaller increments when a run stops "
                                           "before rho 0.95")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Reference curve CSV")->required();
  cmd->add_option("--plot", a->plot, "PNG of the three stresses against density");
  cmd->callback([a, &ctx] { run(*a, ctx); });
}

}  // namespace densa::apps
