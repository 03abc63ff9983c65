// densa pack, densa compact, densa voronoi: the DEM engine from the command line.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <string>
#include <utility>

#include "apps/commands.hpp"
#include "apps/runs.hpp"
#include "dem/engine/engine.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/packing_file.hpp"
#include "dem/io/plot.hpp"
#include "dem/io/vtk.hpp"

namespace densa::apps {
namespace {

struct PackCli {
  PackArgs args;
  std::string out;
};

void run_pack(const PackCli& cli, const Context& ctx) {
  const PackArgs& a = cli.args;
  engine::PackOptions o = pack_options(a);
  o.progress_seconds = 5.0;
  const auto p = engine::random_packing(o);
  io::write_packing_file(cli.out, p, io::provenance("densa pack", ctx.command_line));
  std::fprintf(stderr, "densa pack: %zu spheres, density %.4f, %s, seed %u -> %s\n", p.centres.size(),
               p.density(), a.periodic ? "periodic" : "walls", a.seed, cli.out.c_str());
}

struct CompactCli {
  CompactArgs args;
  std::string out, plot, vtk;
};

void run_compact(const CompactCli& cli, const Context& ctx) {
  const CompactArgs& a = cli.args;
  const Packing packing = io::read_packing_file(a.packing);
  const Material mat = resolve_material(a.material);
  const LawOptions law = resolve_law(a.law, &a.material);
  const engine::CompactionOptions o = compaction_options(a, packing);
  const bool periodic = packing.periodic[0];
  engine::RunHooks hooks;
  int snapshot = 0;
  if (!cli.vtk.empty()) {
    std::filesystem::create_directories(cli.vtk);
    hooks.on_measure = [&](const engine::Measurement& m, const auto& x, const auto& r, const auto& rho) {
      // A press cycle's snapshots carry their phase in the name (one series per phase).
      const std::string name = a.cycle ? fmt::format("{}/particles_{}_{:04d}.vtk", cli.vtk,
                                                     engine::kPhaseNames[m.phase], snapshot++)
                                       : fmt::format("{}/particles_{:04d}.vtk", cli.vtk, snapshot++);
      io::write_vtk_particles(name, x, r, rho,
                              fmt::format("densa compact step {} density {:.4f} phase {}", m.step,
                                          m.density, engine::kPhaseNames[m.phase]));
    };
  }
  std::fprintf(stderr, "densa compact: %zu spheres, %s, %s, %s law, to rho %.3f\n",
               packing.centres.size(), periodic ? "periodic" : "walls", a.path.c_str(),
               a.law.law.c_str(), a.rho_max);
  const auto r = engine::run_compaction(packing, mat, law, o, hooks);
  const io::CurveFile f =
      compaction_curve(a, packing, mat, law, o, r, io::provenance("densa compact", ctx.command_line));
  const std::string outcome = compaction_outcome(o, r);
  io::write_curve_file(cli.out, f);
  if (r.rho_cap_steps > 0)
    std::fprintf(stderr, "densa compact: warning: contacts read rho at rho_cap = %g on %ld steps "
                         "(from step %ld, at most %ld at once); see the curve's metadata\n",
                 law.rho_cap, r.rho_cap_steps, r.rho_cap_first_step, r.rho_cap_contacts_max);
  std::fprintf(stderr, "densa compact: %s in %ld steps, %.1f s (%ld tessellations, %.2f s) -> %s\n",
               r.reached_target ? outcome.c_str() : r.stop_reason.c_str(),
               r.steps, r.wall_seconds, r.tessellations, r.voronoi_seconds, cli.out.c_str());
  {  // where the time went, as LAMMPS's breakdown; stages under 0.5 % of the run left out
    const engine::StageSeconds& st = r.stages;
    const std::pair<const char*, double> stage[] = {
        {"forces", st.forces},         {"neighbours", st.neighbours},       {"integration", st.integration},
        {"local density", st.local_density}, {"radii", st.radii},           {"boundary", st.boundary},
        {"output", st.output},         {"other", r.other_seconds()}};
    std::string line;
    for (const auto& [name, seconds] : stage)
      if (seconds >= 0.005 * r.wall_seconds || line.empty())
        line += fmt::format("{}{} {:.2f} s ({:.0f} %)", line.empty() ? "" : ", ", name, seconds,
                            r.wall_seconds > 0 ? 100.0 * seconds / r.wall_seconds : 0.0);
    std::fprintf(stderr, "densa compact: time in %s\n", line.c_str());
  }
  if (r.cycle.done)
    std::fprintf(stderr, "densa compact: peak density %.4f, top punch %.4g MPa (bottom/top %.3f); residual die "
                         "stress %.4g MPa; released: density %.4f, spring-back axial %.3g %%, radial %.3g %%\n",
                 r.cycle.peak_density, r.cycle.peak_punch_stress * 1e-6, r.cycle.peak_bottom_ratio,
                 r.cycle.residual_die_stress * 1e-6, r.cycle.final_density, 100 * r.cycle.springback_axial,
                 100 * r.cycle.springback_radial);
  if (!cli.plot.empty() && a.cycle && !periodic) {
    // The whole cycle: the punches and the die wall against the density (the unloading and the
    // release come back along the density axis).
    io::PlotSpec spec{fmt::format("DEM press cycle, {} spheres, {}, {} law", packing.centres.size(),
                                  mat.name, a.law.law),
                      "relative density (box)", "wall stress [MPa] (compression positive)", false, {}};
    const auto rho = f.column("rho");
    spec.series.push_back({"top punch (zhi)", rho, f.column("wall_zhi_MPa")});
    spec.series.push_back({"bottom punch (zlo)", rho, f.column("wall_zlo_MPa")});
    spec.series.push_back({"die wall (xlo)", rho, f.column("wall_xlo_MPa")});
    io::plot(cli.plot, spec);
  } else if (!cli.plot.empty()) {
    io::PlotSpec spec{fmt::format("DEM {} compaction, {} spheres, {}, {} law", a.path,
                                  packing.centres.size(), mat.name, a.law.law),
                      "relative density", "stress [MPa] (compression positive)", false, {}};
    const auto rho = f.column("rho");
    for (const char* c : {"sxx_MPa", "syy_MPa", "szz_MPa"}) spec.series.push_back({c, rho, f.column(c)});
    io::plot(cli.plot, spec);
  }
}

struct VoronoiArgs {
  std::string packing, out, backend = "voro++";
  int threads = 1;
};

void run_voronoi(const VoronoiArgs& a, const Context& ctx) {
  // Cells of a compacted packing too (another code's, say): its spheres overlap.
  const auto p = io::read_packing_file(a.packing, Packing::kAnyOverlap);
  const VoronoiCells cells =
      voronoi_cells(p, a.packing, io::provenance("densa voronoi", ctx.command_line), a.backend, a.threads);
  io::write_curve_file(a.out, cells.table);
  std::fprintf(stderr, "densa voronoi: %zu cells, sum / box = %.12f -> %s\n", p.centres.size(),
               cells.total / (p.hi - p.lo).prod(), a.out.c_str());
}

}  // namespace

void register_dem(CLI::App& app, const Context& ctx) {
  {
    auto* cmd = app.add_subcommand("pack", "Random loose packing (x y z r text, YADE-compatible)");
    auto cli = std::make_shared<PackCli>();
    PackArgs* a = &cli->args;
    cmd->add_option("--count", a->count, "Number of spheres")->capture_default_str();
    cmd->add_option("--radius-mm", a->radius_mm, "Mean radius [mm]")->capture_default_str();
    cmd->add_option("--polydispersity", a->polydispersity, "Radii uniform in r (1 +- p)")->capture_default_str();
    cmd->add_option("--density", a->density, "Target density (cube box); 0: use --box-mm")->capture_default_str();
    cmd->add_option("--box-mm", a->box_mm, "Box edges 'x,y,z' [mm]")->capture_default_str();
    cmd->add_flag("--periodic", a->periodic, "Periodic along all axes (default: six walls)");
    cmd->add_option("--seed", a->seed, "Seed of the random placement")->capture_default_str();
    cmd->add_option("--out", cli->out, "Packing file")->required();
    cmd->callback([cli, &ctx] { run_pack(*cli, ctx); });
  }
  {
    auto* cmd = app.add_subcommand("compact", "DEM compaction of a packing (walls or periodic)");
    auto cli = std::make_shared<CompactCli>();
    CompactArgs* a = &cli->args;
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
    cmd->add_option("--skin", a->skin,
                    "Neighbour-list skin in smallest radii, in (0, 2]: larger rebuilds less often but tests more "
                    "pairs a step (what pays where: bench/README.md)")
        ->capture_default_str();
    cmd->add_option("--voronoi-displacement", a->voronoi_displacement,
                    "Re-tessellate when a particle moved this x R_min off the affine field")->capture_default_str();
    cmd->add_option("--voronoi-volume", a->voronoi_volume, "... or the box volume changed by this")->capture_default_str();
    cmd->add_option("--voronoi-every", a->voronoi_every, "Re-tessellate every k steps instead (0: off)")->capture_default_str();
    cmd->add_flag("--servo", a->servo,
                  "Isostatic by stress: the axes share the strain so their stresses stay equal");
    cmd->add_flag("--no-voronoi-skip", a->no_voronoi_skip,
                  "Refresh even while every cell is certainly below rho0");
    cmd->add_option("--voronoi-backend", a->voronoi_backend,
                    "voro++ or cgal: the power cells' library (the same cells to rounding)")->capture_default_str();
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
    cmd->add_option("--threads", a->threads, "Threads (every per-particle and per-contact pass, and the tessellation's cells)")->capture_default_str();
    cmd->add_option("--out", cli->out, "Curve CSV")->required();
    cmd->add_option("--plot", cli->plot, "PNG of the stresses");
    cmd->add_option("--vtk", cli->vtk, "Folder for VTK particle snapshots (one per curve point)");
    cmd->add_option("--checkpoint", a->checkpoint, "Checkpoint file, written periodically and at the end");
    cmd->add_option("--checkpoint-seconds", a->checkpoint_seconds, "Wall time between checkpoints")
        ->capture_default_str();
    cmd->add_flag("--resume", a->resume, "Continue from --checkpoint (same inputs) when it exists");
    cmd->callback([cli, &ctx] { run_compact(*cli, ctx); });
  }
  {
    auto* cmd = app.add_subcommand("voronoi", "Power-Voronoi cell volumes and local solid fractions");
    auto a = std::make_shared<VoronoiArgs>();
    cmd->add_option("--packing", a->packing, "Packing file (its spheres may overlap: a compacted packing)")->required();
    cmd->add_option("--out", a->out, "Cells CSV")->required();
    cmd->add_option("--backend", a->backend, "voro++ or cgal (the same cells to rounding; cgal: the independent cross-check)")
        ->capture_default_str();
    cmd->add_option("--threads", a->threads, "Threads for the cells")->capture_default_str();
    cmd->callback([a, &ctx] { run_voronoi(*a, ctx); });
  }
}

}  // namespace densa::apps
