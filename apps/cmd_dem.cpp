// densa pack, densa compact, densa voronoi: the DEM engine from the command line.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/common_options.hpp"
#include "dem/engine/engine.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/packing_file.hpp"
#include "dem/io/plot.hpp"
#include "dem/io/vtk.hpp"
#include "dem/voronoi/voronoi.hpp"

namespace densa::apps {
namespace {

Eigen::Vector3d parse_triplet(const std::string& s, const char* option) {
  Eigen::Vector3d v;
  std::istringstream in(s);
  char c1 = 0, c2 = 0;
  if (!(in >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',')
    throw InputError(fmt::format("{} '{}' must be three numbers 'a,b,c'", option, s));
  return v;
}

struct PackArgs {
  int count = 32;
  double radius_mm = 0.15, polydispersity = 0.0, density = 0.0;
  std::string box_mm = "1,1,1";
  bool periodic = false;
  unsigned seed = 1;
  std::string out;
};

void run_pack(const PackArgs& a, const Context& ctx) {
  engine::PackOptions o;
  o.count = a.count;
  o.radius = a.radius_mm * 1e-3;
  o.polydispersity = a.polydispersity;
  o.density = a.density;
  o.box = parse_triplet(a.box_mm, "--box-mm") * 1e-3;
  o.periodic = {a.periodic, a.periodic, a.periodic};
  o.seed = a.seed;
  o.progress_seconds = 5.0;
  const auto p = engine::random_packing(o);
  io::write_packing_file(a.out, p, io::provenance("densa pack", ctx.command_line));
  std::fprintf(stderr, "densa pack: %zu spheres, density %.4f, %s, seed %u -> %s\n", p.centres.size(),
               p.density(), a.periodic ? "periodic" : "walls", a.seed, a.out.c_str());
}

struct CompactArgs {
  std::string packing;
  MaterialArgs material;
  LawArgs law;
  std::string path = "isostatic";
  std::string boundary;  // walls | periodic; must match the packing when given
  double rho_max = 0.95;
  double stress_max_mpa = 0.0;
  // Defaults are the engine's.
  double strain_per_step = engine::CompactionOptions{}.strain_per_step;
  double dt_safety = engine::CompactionOptions{}.dt_safety;
  double damping = engine::CompactionOptions{}.local_damping;
  double viscous_damping = engine::CompactionOptions{}.viscous_damping;
  double fixed_dt = engine::CompactionOptions{}.fixed_dt;
  double mass_scale = engine::CompactionOptions{}.mass_scale;
  double voronoi_displacement = engine::CompactionOptions{}.voronoi_displacement;
  double voronoi_volume = engine::CompactionOptions{}.voronoi_volume;
  int voronoi_every = 0;
  bool no_voronoi_skip = false;
  bool no_voronoi_predict = false;
  bool servo = false;
  bool single_action = false;
  bool cycle = false;
  long hold_steps = 0;
  double release_fraction = engine::CompactionOptions{}.release_fraction;
  long cycle_output_steps = engine::CompactionOptions{}.cycle_output_steps;
  double punch_stress_max_mpa = 0.0;
  double friction = 0.0, wall_friction = 0.0, punch_friction = 0.0;
  double output_drho = 0.005;
  int threads = 1;
  std::string out, plot, vtk, checkpoint;
  double checkpoint_seconds = 60.0;
  bool resume = false;
};

void run_compact(const CompactArgs& a, const Context& ctx) {
  const Packing packing = io::read_packing_file(a.packing);
  const Material mat = resolve_material(a.material);
  const LawOptions law = resolve_law(a.law, &a.material);
  engine::CompactionOptions o;
  o.loading = parse_name(kAxialPathNames, a.path, "--path");
  const bool periodic = packing.periodic[0];
  if (!a.boundary.empty() && a.boundary != "walls" && a.boundary != "periodic")
    throw InputError(fmt::format("--boundary: unknown value '{}' (allowed: walls, periodic)", a.boundary));
  if (!a.boundary.empty() && (a.boundary == "periodic") != periodic)
    throw InputError(fmt::format("--boundary {} does not match {}, which is {} (make the packing "
                                 "with or without --periodic)",
                                 a.boundary, a.packing, periodic ? "periodic" : "walled"));
  o.rho_max = a.rho_max;
  o.stress_max = a.stress_max_mpa * 1e6;
  o.strain_per_step = a.strain_per_step;
  o.dt_safety = a.dt_safety;
  o.local_damping = a.damping;
  o.viscous_damping = a.viscous_damping;
  o.fixed_dt = a.fixed_dt;
  o.mass_scale = a.mass_scale;
  o.voronoi_displacement = a.voronoi_displacement;
  o.voronoi_volume = a.voronoi_volume;
  o.voronoi_every = a.voronoi_every;
  o.voronoi_skip_below_rho0 = !a.no_voronoi_skip;
  o.voronoi_predict = !a.no_voronoi_predict;
  o.servo = a.servo;
  o.single_action = a.single_action;
  o.cycle = a.cycle;
  o.hold_steps = a.hold_steps;
  o.release_fraction = a.release_fraction;
  o.cycle_output_steps = a.cycle_output_steps;
  o.punch_stress_max = a.punch_stress_max_mpa * 1e6;
  o.friction = a.friction;
  o.wall_friction = a.wall_friction;
  o.punch_friction = a.punch_friction;
  o.output_drho = a.output_drho;
  o.threads = a.threads;
  o.checkpoint = a.checkpoint;
  o.checkpoint_seconds = a.checkpoint_seconds;
  o.resume = a.resume;
  o.validate();
  engine::RunHooks hooks;
  int snapshot = 0;
  if (!a.vtk.empty()) {
    std::filesystem::create_directories(a.vtk);
    hooks.on_measure = [&](const engine::Measurement& m, const auto& x, const auto& r, const auto& rho) {
      // A press cycle's snapshots carry their phase in the name (one series per phase).
      const std::string name = a.cycle ? fmt::format("{}/particles_{}_{:04d}.vtk", a.vtk,
                                                     engine::kPhaseNames[m.phase], snapshot++)
                                       : fmt::format("{}/particles_{:04d}.vtk", a.vtk, snapshot++);
      io::write_vtk_particles(name, x, r, rho,
                              fmt::format("densa compact step {} density {:.4f} phase {}", m.step,
                                          m.density, engine::kPhaseNames[m.phase]));
    };
  }
  std::fprintf(stderr, "densa compact: %zu spheres, %s, %s, %s law, to rho %.3f\n",
               packing.centres.size(), periodic ? "periodic" : "walls", a.path.c_str(),
               a.law.law.c_str(), a.rho_max);
  const auto r = engine::run_compaction(packing, mat, law, o, hooks);
  io::CurveFile f;
  f.meta = io::provenance("densa compact", ctx.command_line);
  for (auto& kv : law.describe(mat)) f.meta.push_back(kv);
  for (auto& kv : material_meta(mat)) f.meta.push_back(kv);
  f.meta.emplace_back("packing", a.packing);
  f.meta.emplace_back("packing_source", packing.source);
  f.meta.emplace_back("seed", fmt::format("{} (of the packing; the run is deterministic)", packing.seed));
  f.meta.emplace_back("particles", fmt::format("{}", packing.centres.size()));
  f.meta.emplace_back("boundary", periodic ? "periodic" : "walls");
  f.meta.emplace_back("path", a.path);
  {
    std::string options;
    for (const auto& [name, value] : o.describe()) options += (options.empty() ? "" : " ") + name + "=" + value;
    f.meta.emplace_back("options", options);
  }
  const std::string done = a.cycle ? "press cycle done" : "reached rho_max";
  f.meta.emplace_back("result", r.reached_target ? done : "stopped: " + r.stop_reason);
  if (r.cycle.done) {
    const auto& c = r.cycle;
    f.meta.emplace_back("phases", "0 compress, 1 hold, 2 unload (punch drawn back), 3 release (die walls "
                                  "drawn back), 4 done");
    f.meta.emplace_back("cycle_peak", fmt::format("density {:.6f}, top punch {:.6g} MPa, bottom/top {:.4f}, "
                                                  "die walls {:.6g} MPa",
                                                  c.peak_density, c.peak_punch_stress * 1e-6,
                                                  c.peak_bottom_ratio, c.peak_die_stress * 1e-6));
    f.meta.emplace_back("cycle_unloaded", fmt::format("density {:.6f} in the die, residual die-wall stress {:.6g} MPa",
                                                      c.unloaded_density, c.residual_die_stress * 1e-6));
    f.meta.emplace_back("cycle_released",
                        fmt::format("density {:.6f} (box where the walls let go), spring-back axial {:.4e} radial {:.4e}, "
                                    "residual Love-Weber sxx {:.4g} syy {:.4g} szz {:.4g} MPa",
                                    c.final_density, c.springback_axial, c.springback_radial,
                                    c.residual_stress[0] * 1e-6, c.residual_stress[1] * 1e-6,
                                    c.residual_stress[2] * 1e-6));
  }
  f.meta.emplace_back("steps", fmt::format("{}{}", r.steps,
                                           r.resumed_from_step >= 0
                                               ? fmt::format(" (resumed at step {})", r.resumed_from_step)
                                               : std::string()));
  f.meta.emplace_back("tessellations", fmt::format("{} ({:.2f} s; refresh skipped on {} steps, every cell below rho0)",
                                                   r.tessellations, r.voronoi_seconds, r.refreshes_skipped));
  f.meta.emplace_back("rho_drift_at_refresh", fmt::format("max {:.2e} rms {:.2e} mean {:+.2e} (rho of the new cells minus the "
                                                          "rho the law read; {} first-order updates in between)",
                                                          r.rho_jump_max, r.rho_jump_rms, r.rho_jump_mean,
                                                          r.predictions));
  f.meta.emplace_back("contacts_at_rho_cap",
                      r.rho_cap_steps == 0
                          ? std::string("none")
                          : fmt::format("{} steps from step {}, at most {} contacts in one step: the "
                                        "law read rho at rho_cap there (its stiffness capped)",
                                        r.rho_cap_steps, r.rho_cap_first_step, r.rho_cap_contacts_max));
  f.meta.emplace_back("wall_seconds", fmt::format("{:.2f}", r.wall_seconds));
  f.meta.emplace_back("stress_convention",
                      "compression positive; s.. = Love-Weber, wall_.. = wall force / area"
                      "; shear_.. = |tangential force on the wall| / area (friction only)");
  f.columns = {"rho", "sxx_MPa", "syy_MPa", "szz_MPa", "p_MPa"};
  if (!periodic)
    for (const char* w : {"wall_xlo_MPa", "wall_xhi_MPa", "wall_ylo_MPa", "wall_yhi_MPa",
                          "wall_zlo_MPa", "wall_zhi_MPa"})
      f.columns.push_back(w);
  for (const char* c : {"coordination", "inertial_number", "kinetic_J", "wall_work_J",
                        "contact_work_J", "damping_work_J", "step", "time_s", "dt_s", "max_rho_local",
                        "contacts_at_rho_cap"})
    f.columns.push_back(c);
  if (a.cycle) f.columns.push_back("phase");
  const bool friction = o.frictional();
  if (friction) {
    f.columns.push_back("friction_work_J");
    if (!periodic)
      for (const char* w : {"shear_xlo_MPa", "shear_xhi_MPa", "shear_ylo_MPa", "shear_yhi_MPa",
                            "shear_zlo_MPa", "shear_zhi_MPa"})
        f.columns.push_back(w);
  }
  for (const auto& m : r.curve) {
    std::vector<double> row{m.density, m.love_weber[0] * 1e-6, m.love_weber[1] * 1e-6,
                            m.love_weber[2] * 1e-6,
                            (m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3 * 1e-6};
    if (!periodic)
      for (double w : m.wall_stress) row.push_back(w * 1e-6);
    for (double v : {m.coordination, m.inertial_number, m.kinetic_energy, m.wall_work,
                     m.contact_work, m.damping_work, double(m.step), m.time, m.dt, m.max_rho_local,
                     double(m.contacts_at_rho_cap)})
      row.push_back(v);
    if (a.cycle) row.push_back(m.phase);
    if (friction) {
      row.push_back(m.friction_work);
      if (!periodic)
        for (const auto& t : m.wall_shear)
          row.push_back(std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]) * 1e-6);
    }
    f.rows.push_back(std::move(row));
  }
  io::write_curve_file(a.out, f);
  if (r.rho_cap_steps > 0)
    std::fprintf(stderr, "densa compact: warning: contacts read rho at rho_cap = %g on %ld steps "
                         "(from step %ld, at most %ld at once); see the curve's metadata\n",
                 law.rho_cap, r.rho_cap_steps, r.rho_cap_first_step, r.rho_cap_contacts_max);
  std::fprintf(stderr, "densa compact: %s in %ld steps, %.1f s (%ld tessellations, %.2f s) -> %s\n",
               r.reached_target ? done.c_str() : r.stop_reason.c_str(),
               r.steps, r.wall_seconds, r.tessellations, r.voronoi_seconds, a.out.c_str());
  if (r.cycle.done)
    std::fprintf(stderr, "densa compact: peak density %.4f, top punch %.4g MPa (bottom/top %.3f); residual die "
                         "stress %.4g MPa; released: density %.4f, spring-back axial %.3g %%, radial %.3g %%\n",
                 r.cycle.peak_density, r.cycle.peak_punch_stress * 1e-6, r.cycle.peak_bottom_ratio,
                 r.cycle.residual_die_stress * 1e-6, r.cycle.final_density, 100 * r.cycle.springback_axial,
                 100 * r.cycle.springback_radial);
  if (!a.plot.empty() && a.cycle && !periodic) {
    // The whole cycle: the punches and the die wall against the density (the unloading and the
    // release come back along the density axis).
    io::PlotSpec spec{fmt::format("DEM press cycle, {} spheres, {}, {} law", packing.centres.size(),
                                  mat.name, a.law.law),
                      "relative density (box)", "wall stress [MPa] (compression positive)", false, {}};
    const auto rho = f.column("rho");
    spec.series.push_back({"top punch (zhi)", rho, f.column("wall_zhi_MPa")});
    spec.series.push_back({"bottom punch (zlo)", rho, f.column("wall_zlo_MPa")});
    spec.series.push_back({"die wall (xlo)", rho, f.column("wall_xlo_MPa")});
    io::plot(a.plot, spec);
  } else if (!a.plot.empty()) {
    io::PlotSpec spec{fmt::format("DEM {} compaction, {} spheres, {}, {} law", a.path,
                                  packing.centres.size(), mat.name, a.law.law),
                      "relative density", "stress [MPa] (compression positive)", false, {}};
    const auto rho = f.column("rho");
    for (const char* c : {"sxx_MPa", "syy_MPa", "szz_MPa"}) spec.series.push_back({c, rho, f.column(c)});
    io::plot(a.plot, spec);
  }
}

struct VoronoiArgs {
  std::string packing, out;
};

void run_voronoi(const VoronoiArgs& a, const Context& ctx) {
  const auto p = io::read_packing_file(a.packing);
  const auto res = voronoi::power_cells(p.centres, p.radii, {p.lo, p.hi, p.periodic});
  io::CurveFile f;
  f.meta = io::provenance("densa voronoi", ctx.command_line);
  f.meta.emplace_back("packing", a.packing);
  f.meta.emplace_back("tessellation", "power (radical) Voronoi, weights R^2, CGAL regular triangulation");
  f.meta.emplace_back("box_volume_m3", fmt::format("{:.10g}", (p.hi - p.lo).prod()));
  f.meta.emplace_back("cells_sum_m3", fmt::format("{:.10g}", res.total));
  f.columns = {"particle", "x_m", "y_m", "z_m", "r_m", "cell_volume_m3", "rho_local"};
  for (std::size_t i = 0; i < p.centres.size(); ++i)
    f.rows.push_back({double(i), p.centres[i].x(), p.centres[i].y(), p.centres[i].z(), p.radii[i],
                      res.volume[i],
                      4.0 / 3.0 * M_PI * p.radii[i] * p.radii[i] * p.radii[i] / res.volume[i]});
  io::write_curve_file(a.out, f);
  std::fprintf(stderr, "densa voronoi: %zu cells, sum / box = %.12f -> %s\n", p.centres.size(),
               res.total / (p.hi - p.lo).prod(), a.out.c_str());
}

}  // namespace

void register_dem(CLI::App& app, const Context& ctx) {
  {
    auto* cmd = app.add_subcommand("pack", "Random loose packing (x y z r text, YADE-compatible)");
    auto a = std::make_shared<PackArgs>();
    cmd->add_option("--count", a->count, "Number of spheres")->capture_default_str();
    cmd->add_option("--radius-mm", a->radius_mm, "Mean radius [mm]")->capture_default_str();
    cmd->add_option("--polydispersity", a->polydispersity, "Radii uniform in r (1 +- p)")->capture_default_str();
    cmd->add_option("--density", a->density, "Target density (cube box); 0: use --box-mm")->capture_default_str();
    cmd->add_option("--box-mm", a->box_mm, "Box edges 'x,y,z' [mm]")->capture_default_str();
    cmd->add_flag("--periodic", a->periodic, "Periodic along all axes (default: six walls)");
    cmd->add_option("--seed", a->seed, "Seed of the random placement")->capture_default_str();
    cmd->add_option("--out", a->out, "Packing file")->required();
    cmd->callback([a, &ctx] { run_pack(*a, ctx); });
  }
  {
    auto* cmd = app.add_subcommand("compact", "DEM compaction of a packing (walls or periodic)");
    auto a = std::make_shared<CompactArgs>();
    cmd->add_option("--packing", a->packing, "Packing file (densa pack or YADE text)")->required();
    add_material_options(cmd, a->material);
    add_law_options(cmd, a->law);
    cmd->add_option("--path", a->path, "isostatic or die (z)")->capture_default_str();
    cmd->add_option("--boundary", a->boundary, "walls or periodic (checked against the packing)");
    cmd->add_option("--rho-max", a->rho_max, "Final density")->capture_default_str();
    cmd->add_option("--stress-max-MPa", a->stress_max_mpa, "Or stop at this mean stress (0: off)")
        ->capture_default_str();
    cmd->add_option("--strain-per-step", a->strain_per_step, "Log strain per step of a loaded axis")->capture_default_str();
    cmd->add_option("--dt-safety", a->dt_safety, "Fraction of sqrt(m/K) used as step")->capture_default_str();
    cmd->add_option("--damping", a->damping, "Cundall local damping")->capture_default_str();
    cmd->add_option("--viscous-damping", a->viscous_damping,
                    "Viscous normal damping of pair contacts, fraction of critical, in [0, 1)")
        ->capture_default_str();
    cmd->add_option("--fixed-dt", a->fixed_dt, "A fixed time step [s] instead of the adaptive one (0: adaptive)")
        ->capture_default_str();
    cmd->add_option("--mass-scale", a->mass_scale, "Mass scaling factor")->capture_default_str();
    cmd->add_option("--voronoi-displacement", a->voronoi_displacement,
                    "Re-tessellate when a particle moved this x R_min off the affine field")->capture_default_str();
    cmd->add_option("--voronoi-volume", a->voronoi_volume, "... or the box volume changed by this")->capture_default_str();
    cmd->add_option("--voronoi-every", a->voronoi_every, "Re-tessellate every k steps instead (0: off)")->capture_default_str();
    cmd->add_flag("--servo", a->servo,
                  "Isostatic by stress: the axes share the strain so their stresses stay equal");
    cmd->add_flag("--no-voronoi-skip", a->no_voronoi_skip,
                  "Refresh even while every cell is certainly below rho0");
    cmd->add_flag("--no-voronoi-predict", a->no_voronoi_predict,
                  "Between tessellations scale the cells with the box (default: first-order update from the motion)");
    cmd->add_flag("--single-action", a->single_action, "Die between walls: only the top punch moves");
    cmd->add_flag("--cycle", a->cycle,
                  "Press cycle (die between walls): compress to --rho-max or --punch-stress-MPa, hold, "
                  "unload the punch, release the die walls");
    cmd->add_option("--punch-stress-MPa", a->punch_stress_max_mpa, "Die: stop compressing at this top punch stress (0: off)")
        ->capture_default_str();
    cmd->add_option("--hold-steps", a->hold_steps, "Press cycle: steps at rest after the compression")->capture_default_str();
    cmd->add_option("--release-fraction", a->release_fraction,
                    "Press cycle: a wall is off when its force is below this share of its value at the phase's start")
        ->capture_default_str();
    cmd->add_option("--cycle-output-steps", a->cycle_output_steps, "Press cycle: a curve point every this many steps after the compression")
        ->capture_default_str();
    cmd->add_option("--friction", a->friction, "Coulomb friction between particles, in [0, 2] (0: frictionless)")
        ->capture_default_str();
    cmd->add_option("--wall-friction", a->wall_friction, "Coulomb friction against the x and y walls (the die)")
        ->capture_default_str();
    cmd->add_option("--punch-friction", a->punch_friction, "Coulomb friction against the z walls (the punches)")
        ->capture_default_str();
    cmd->add_option("--output-drho", a->output_drho, "A curve point every this much density")->capture_default_str();
    cmd->add_option("--threads", a->threads, "OpenMP threads (every per-particle and per-contact pass, and the tessellation's cells)")->capture_default_str();
    cmd->add_option("--out", a->out, "Curve CSV")->required();
    cmd->add_option("--plot", a->plot, "PNG of the stresses");
    cmd->add_option("--vtk", a->vtk, "Folder for VTK particle snapshots (one per curve point)");
    cmd->add_option("--checkpoint", a->checkpoint, "Checkpoint file, written periodically and at the end");
    cmd->add_option("--checkpoint-seconds", a->checkpoint_seconds, "Wall time between checkpoints")
        ->capture_default_str();
    cmd->add_flag("--resume", a->resume, "Continue from --checkpoint (same inputs) when it exists");
    cmd->callback([a, &ctx] { run_compact(*a, ctx); });
  }
  {
    auto* cmd = app.add_subcommand("voronoi", "Power-Voronoi cell volumes and local solid fractions");
    auto a = std::make_shared<VoronoiArgs>();
    cmd->add_option("--packing", a->packing, "Packing file")->required();
    cmd->add_option("--out", a->out, "Cells CSV")->required();
    cmd->callback([a, &ctx] { run_voronoi(*a, ctx); });
  }
}

}  // namespace densa::apps
