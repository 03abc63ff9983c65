#include "apps/runs.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <sstream>

#include "dem/voronoi/voronoi.hpp"
#include "unitcell/curve_table.hpp"
#include "unitcell/unit_cell.hpp"

namespace densa::apps {
namespace {

Eigen::Vector3d parse_direction(const std::string& s) {
  Eigen::Vector3d d;
  std::istringstream in(s);
  char c1 = 0, c2 = 0;
  if (!(in >> d.x() >> c1 >> d.y() >> c2 >> d.z()) || c1 != ',' || c2 != ',' || !in.eof())
    throw InputError(fmt::format("--strain '{}' must be three numbers 'dx,dy,dz'", s));
  return d;
}

Eigen::Vector3d parse_triplet(const std::string& s, const char* option) {
  Eigen::Vector3d v;
  std::istringstream in(s);
  char c1 = 0, c2 = 0;
  if (!(in >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',')
    throw InputError(fmt::format("{} '{}' must be three numbers 'a,b,c'", option, s));
  return v;
}

}  // namespace

UnitcellRun run_unitcell(const UnitcellArgs& a, const io::Meta& provenance) {
  UnitcellRun run;
  run.material = resolve_material(a.material);
  run.law = resolve_law(a.law, &a.material);
  const Material& mat = run.material;
  const LawOptions& law = run.law;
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
  run.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  run.path_name = path.name;
  run.rho_capped = curve.rho_capped;

  io::CurveFile& f = run.curve;
  f = unitcell::to_curve_file(curve);
  f.meta = provenance;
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
  return run;
}

engine::PackOptions pack_options(const PackArgs& a) {
  engine::PackOptions o;
  o.count = a.count;
  o.radius = a.radius_mm * 1e-3;
  o.polydispersity = a.polydispersity;
  o.density = a.density;
  o.box = parse_triplet(a.box_mm, "--box-mm") * 1e-3;
  o.periodic = {a.periodic, a.periodic, a.periodic};
  o.seed = a.seed;
  return o;
}

engine::CompactionOptions compaction_options(const CompactArgs& a, const Packing& packing) {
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
  o.skin = a.skin;
  o.voronoi_displacement = a.voronoi_displacement;
  o.voronoi_volume = a.voronoi_volume;
  o.voronoi_every = a.voronoi_every;
  o.voronoi_skip_below_rho0 = !a.no_voronoi_skip;
  o.voronoi_predict = !a.no_voronoi_predict;
  o.voronoi_backend = parse_name(voronoi::kBackends, a.voronoi_backend, "--voronoi-backend");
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
  return o;
}

CompactionTable compaction_table(const Packing& packing, const engine::CompactionOptions& o) {
  return {packing.periodic[0], o.cycle, o.frictional()};
}

std::vector<std::string> CompactionTable::columns() const {
  std::vector<std::string> c = {"rho", "sxx_MPa", "syy_MPa", "szz_MPa", "p_MPa"};
  if (!periodic)
    for (const char* w : {"wall_xlo_MPa", "wall_xhi_MPa", "wall_ylo_MPa", "wall_yhi_MPa",
                          "wall_zlo_MPa", "wall_zhi_MPa"})
      c.push_back(w);
  for (const char* n : {"coordination", "inertial_number", "kinetic_J", "wall_work_J",
                        "contact_work_J", "damping_work_J", "step", "time_s", "dt_s", "max_rho_local",
                        "contacts_at_rho_cap"})
    c.push_back(n);
  if (cycle) c.push_back("phase");
  if (friction) {
    c.push_back("friction_work_J");
    if (!periodic)
      for (const char* w : {"shear_xlo_MPa", "shear_xhi_MPa", "shear_ylo_MPa", "shear_yhi_MPa",
                            "shear_zlo_MPa", "shear_zhi_MPa"})
        c.push_back(w);
  }
  return c;
}

std::vector<double> CompactionTable::row(const engine::Measurement& m) const {
  std::vector<double> row{m.density, m.love_weber[0] * 1e-6, m.love_weber[1] * 1e-6,
                          m.love_weber[2] * 1e-6,
                          (m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3 * 1e-6};
  if (!periodic)
    for (double w : m.wall_stress) row.push_back(w * 1e-6);
  for (double v : {m.coordination, m.inertial_number, m.kinetic_energy, m.wall_work,
                   m.contact_work, m.damping_work, double(m.step), m.time, m.dt, m.max_rho_local,
                   double(m.contacts_at_rho_cap)})
    row.push_back(v);
  if (cycle) row.push_back(m.phase);
  if (friction) {
    row.push_back(m.friction_work);
    if (!periodic)
      for (const auto& t : m.wall_shear)
        row.push_back(std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]) * 1e-6);
  }
  return row;
}

std::string compaction_outcome(const engine::CompactionOptions& o, const engine::CompactionResult& r) {
  return r.reached_target ? (o.cycle ? "press cycle done" : "reached rho_max") : "stopped: " + r.stop_reason;
}

io::CurveFile compaction_curve(const CompactArgs& a, const Packing& packing, const Material& mat,
                               const LawOptions& law, const engine::CompactionOptions& o,
                               const engine::CompactionResult& r, const io::Meta& provenance) {
  const bool periodic = packing.periodic[0];
  io::CurveFile f;
  f.meta = provenance;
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
  f.meta.emplace_back("result", compaction_outcome(o, r));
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
  f.meta.emplace_back("neighbour_builds", std::to_string(r.neighbour_builds));
  if (r.states_returned > 0)  // a law with a state: pairs that left the list and came back with it
    f.meta.emplace_back("states_returned", std::to_string(r.states_returned));
  f.meta.emplace_back("tessellations",
                      fmt::format("{} ({:.2f} s; refresh skipped on {} steps, every cell below rho0{})",
                                  r.tessellations, r.voronoi_seconds, r.refreshes_skipped,
                                  r.voronoi_exact_fallbacks == 0
                                      ? std::string()
                                      : fmt::format("; {} by CGAL, voro++'s cells not tiling the box or one empty",
                                                    r.voronoi_exact_fallbacks)));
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
  const engine::StageSeconds& st = r.stages;
  f.meta.emplace_back("stage_seconds",
                      fmt::format("neighbours {:.3f}, radii {:.3f}, local_density {:.3f}, forces {:.3f}, boundary "
                                  "{:.3f}, integration {:.3f}, output {:.3f}, other {:.3f} (this process's run)",
                                  st.neighbours, st.radii, st.local_density, st.forces, st.boundary,
                                  st.integration, st.output, r.other_seconds()));
  f.meta.emplace_back("stress_convention",
                      "compression positive; s.. = Love-Weber, wall_.. = wall force / area"
                      "; shear_.. = |tangential force on the wall| / area (friction only)");
  const CompactionTable table = compaction_table(packing, o);
  f.columns = table.columns();
  for (const auto& m : r.curve) f.rows.push_back(table.row(m));
  return f;
}

VoronoiCells voronoi_cells(const Packing& p, const std::string& packing_name, const io::Meta& provenance,
                           const std::string& backend_name, int threads) {
  const auto backend = parse_name(voronoi::kBackends, backend_name, "--backend");
  if (threads < 1) throw InputError(fmt::format("--threads = {} must be at least 1", threads));
  const auto res = voronoi::power_cells(p.centres, p.radii, {p.lo, p.hi, p.periodic},
                                        {.backend = backend, .threads = threads, .derivatives = false});
  VoronoiCells cells;
  cells.total = res.total;
  io::CurveFile& f = cells.table;
  f.meta = provenance;
  f.meta.emplace_back("packing", packing_name);
  std::string how = res.backend == voronoi::Backend::voro ? "voro++ (radical cells)" : "CGAL regular triangulation";
  if (res.backend != backend) how += " (voro++'s cells did not tile the box, or one came out empty)";
  f.meta.emplace_back("tessellation", "power (radical) Voronoi, weights R^2, " + how);
  f.meta.emplace_back("threads", std::to_string(threads));
  f.meta.emplace_back("box_volume_m3", fmt::format("{:.10g}", (p.hi - p.lo).prod()));
  f.meta.emplace_back("cells_sum_m3", fmt::format("{:.10g}", res.total));
  f.columns = {"particle", "x_m", "y_m", "z_m", "r_m", "cell_volume_m3", "rho_local"};
  for (std::size_t i = 0; i < p.centres.size(); ++i)
    f.rows.push_back({double(i), p.centres[i].x(), p.centres[i].y(), p.centres[i].z(), p.radii[i],
                      res.volume[i],
                      4.0 / 3.0 * M_PI * p.radii[i] * p.radii[i] * p.radii[i] / res.volume[i]});
  return cells;
}

}  // namespace densa::apps
