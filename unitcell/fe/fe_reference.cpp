#include "unitcell/fe/fe_reference.hpp"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <tuple>

#include "dem/common/error.hpp"
#include "dem/common/interpolate.hpp"
#include "dem/laws/storakers.hpp"
#include "dem/io/text_file.hpp"
#include "unitcell/fe/ccx_run.hpp"

namespace densa::unitcell::fe {
namespace fs = std::filesystem;

FeResult run_fe_reference(const FeOptions& o, bool verbose, const FeProgress& on_step) {
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  CcxJob job;
  job.ccx = o.ccx;
  job.threads = o.threads;
  const std::string solver = ccx_version(o.ccx);  // also the check that ccx is there
  job.inputs = o.cache_inputs(solver);
  job.dir = (fs::path(o.work_dir) / o.cache_key(solver)).string();
  std::optional<CcxRun> run = find_finished_run(job);
  if (run) {
    if (verbose) std::fprintf(stderr, "densa fe-reference: reusing the finished run in %s\n", job.dir.c_str());
  } else {
    fs::create_directories(job.dir);
    if (verbose) {
      if (o.graded())
        std::fprintf(stderr, "densa fe-reference: meshing (Gmsh, size %.3g R, %.3g R within %.3g R of "
                     "the contacts, graded over %.3g R)\n", o.mesh_fraction, o.contact_mesh_fraction,
                     o.contact_zone, o.contact_grading);
      else
        std::fprintf(stderr, "densa fe-reference: meshing (Gmsh, size %.3g R)\n", o.mesh_fraction);
    }
    const std::string mesher = o.mesher.empty() ? default_mesher_path() : o.mesher;
    const double R = o.radius_mm;
    const OctantMesh mesh = mesh_octant_program(
        mesher, R, o.mesh_fraction * R, (fs::path(job.dir) / "octant.mesh").string(),
        o.graded() ? o.contact_mesh_fraction * R : 0.0, o.graded() ? o.contact_zone * R : 0.0,
        o.graded() ? o.contact_grading * R : 0.0);
    if (verbose)
      std::fprintf(stderr, "densa fe-reference: %zu nodes, %zu tetrahedra; running CalculiX in %s\n",
                   mesh.nodes.size(), mesh.tets.size(), job.dir.c_str());
    run = run_ccx(job, calculix_deck(mesh, o), mesh.nodes.size(), mesh.tets.size(), t0, verbose, on_step);
  }
  FeResult r;
  r.work_dir = run->dir;
  r.job = run->job;
  r.from_cache = run->from_cache;
  r.wall_seconds = run->wall_seconds;
  r.nodes = run->nodes;
  r.elements = run->elements;
  const CcxLog log = scan_ccx_log(run->log);
  r.stop_reason = log.stop_reason;
  r.solver_version = log.solver_version;
  const fs::path dat = fs::path(r.work_dir) / "cell.dat";
  if (const auto text = io::read_text_file(dat.string()))
    r.increments = fe_increments(parse_ccx_dat(*text, dat.string()), o, dat.string());
  if (r.increments.empty())
    throw SimulationError(fmt::format("fe-reference: CalculiX converged no increment ({}); see {}",
                                      r.stop_reason.empty() ? "no message" : r.stop_reason,
                                      (fs::path(r.work_dir) / "cell.log").string()));
  r.completed = r.increments.back().time >= 1.0 - 1e-9;
  if (r.solver_version.empty()) r.solver_version = "CalculiX (version not printed)";
  return r;
}

namespace {

// Max relative difference of szz between two runs on their common density range above 0.6.
std::pair<double, double> mesh_difference(const FeResult& a, const FeResult& b) {
  std::vector<double> rho, szz;
  for (const auto& q : b.increments) {
    rho.push_back(q.rho);
    szz.push_back(q.szz);
  }
  double worst = 0.0, at = 0.0;
  for (const auto& p : a.increments) {
    if (p.rho < 0.6) continue;
    const double s = interpolate(rho, szz, p.rho);  // NaN beyond b's range: skipped
    if (std::isfinite(s) && std::abs(p.szz / s - 1.0) > worst) {
      worst = std::abs(p.szz / s - 1.0);
      at = p.rho;
    }
  }
  return {worst, at};
}

}  // namespace

FeStudy run_fe_study(const FeOptions& opt, const FeStudyOptions& study, bool verbose,
                     const FeProgress& on_step) {
  FeStudy s;
  s.options = opt;
  auto& o = s.options;
  o.validate();
  s.result = run_fe_reference(o, verbose, on_step);
  for (int k = 0; k < study.retries && s.result.increments.back().rho < std::min(0.95, o.rho_max - 1e-6); ++k) {
    if (verbose)
      std::fprintf(stderr, "densa fe-reference: stopped at rho %.4f; retrying with smaller increments\n",
                   s.result.increments.back().rho);
    s.retry_note += fmt::format("{}first try with max increment {} stopped at rho {:.4f} ({}); ",
                                s.retry_note.empty() ? "" : "; ", o.max_increment,
                                s.result.increments.back().rho, s.result.stop_reason);
    o.max_increment /= 4;
    o.initial_increment = std::min(o.initial_increment, o.max_increment);
    o.validate();
    s.result = run_fe_reference(o, verbose, on_step);
  }
  if (study.study_fraction > 0) {
    s.study_fraction = study.study_fraction;
    const FeOptions coarse = s.coarse_options();
    coarse.validate();
    if (verbose)
      std::fprintf(stderr, "densa fe-reference: mesh study, second size %.4g R\n", coarse.mesh_fraction);
    s.coarse = run_fe_reference(coarse, verbose, on_step);
    std::tie(s.mesh_difference, s.mesh_difference_at) = mesh_difference(s.result, *s.coarse);
  }
  return s;
}

io::CurveFile fe_study_curve(const FeStudy& s, const io::Meta& provenance) {
  io::CurveFile f = fe_curve(s.result, s.options, provenance);
  if (!s.retry_note.empty()) f.meta.emplace_back("retries", s.retry_note);
  if (s.coarse)
    f.meta.emplace_back("uncertainty_mesh",
                        fmt::format("max |szz(size {:.4g} R) / szz(size {:.4g} R) - 1| = {:.4f} at "
                                    "rho {:.4f} (rho > 0.6, common range)",
                                    s.options.mesh_fraction, s.study_fraction, s.mesh_difference,
                                    s.mesh_difference_at));
  return f;
}

FeChecks fe_checks(const FeResult& r, const FeOptions& o) {
  FeChecks c;
  const double R = o.radius_mm * 1e-3;
  const auto d = final_displacements(o);
  const int axis = 2;  // the loaded face in both paths
  // Storakers at small indentation: F_FE / F_Storakers(delta = 2 u, R* = R/2) (mirror rule).
  std::vector<std::pair<double, double>> ratio;  // (u/R, ratio)
  for (const auto& inc : r.increments) {
    const double u = amplitude_at(o, inc.time) * d[axis] * 1e-3;  // m
    const double fs = laws::storakers_loading_force(2 * u, R / 2, o.material.sigma0, o.material.m);
    if (u > 0 && fs > 0) ratio.emplace_back(u / R, inc.fz / fs);
  }
  for (const auto& [ur, q] : ratio)
    if (ur <= 0.03) {
      c.storakers_ratio = q;
      c.storakers_at = ur;
    }
  if (o.path == PathKind::isostatic) {
    for (const auto& inc : r.increments) {
      const double mean = (inc.fx + inc.fy + inc.fz) / 3;
      if (inc.rho < 0.55 || mean <= 0) continue;
      const double spread =
          std::max({inc.fx, inc.fy, inc.fz}) / mean - std::min({inc.fx, inc.fy, inc.fz}) / mean;
      c.face_spread = std::max(c.face_spread, spread);
    }
  }
  return c;
}

io::CurveFile fe_curve(const FeResult& r, const FeOptions& o, const io::Meta& prov) {
  io::CurveFile f;
  f.meta = prov;
  const bool iso = o.path == PathKind::isostatic;
  f.meta.emplace_back("source", "finite-element unit cell computed by densa fe-reference "
                                "(CalculiX), see the command above");
  f.meta.emplace_back("material", o.material.name);
  f.meta.emplace_back("sigma0_MPa", fmt::format("{}", o.material.sigma0 * 1e-6));
  f.meta.emplace_back("m", fmt::format("{}", o.material.m));
  f.meta.emplace_back("E_GPa", fmt::format("{}", o.material.young * 1e-9));
  f.meta.emplace_back("nu", fmt::format("{}", o.material.poisson));
  f.meta.emplace_back("lattice", "sc");
  f.meta.emplace_back("path", iso ? "isostatic" : "die");
  f.meta.emplace_back("solver", r.solver_version);
  f.meta.emplace_back("model", fmt::format("1/8 sphere R = {} mm, 3 symmetry planes, NLGEOM, "
                                           "static, step time linear in rho",
                                           o.radius_mm));
  const std::string graded =
      o.graded() ? fmt::format(", {} R within {} R of the three contact points, growing linearly "
                               "to the size over {} R further (Gmsh Distance + Threshold fields)",
                               o.contact_mesh_fraction, o.contact_zone, o.contact_grading)
                 : "";
  f.meta.emplace_back("mesh", fmt::format("Gmsh, C3D10 second-order tetrahedra, size {} R{}; sphere: "
                                          "{} nodes, {} elements",
                                          o.mesh_fraction, graded, r.nodes, r.elements));
  f.meta.emplace_back("contact", fmt::format("frictionless surface-to-surface penalty, linear "
                                             "pressure-overclosure slope {} E / {}element size; "
                                             "faces are C3D8 blocks of modulus {} E",
                                             o.penalty_factor, o.graded() ? "contact " : "",
                                             o.block_factor));
  f.meta.emplace_back("hardening", fmt::format("*PLASTIC table of {} rows: sigma0 eps^(1/m) against "
                                               "plastic strain eps - sigma/E, total strain to {}, "
                                               "above linear elasticity",
                                               o.hardening_points, o.max_strain));
  f.meta.emplace_back("increments", fmt::format("initial {}, min {}, max {} of the step",
                                                o.initial_increment, o.min_increment,
                                                o.max_increment));
  f.meta.emplace_back("converged_to_rho", fmt::format("{:.5f}", r.increments.back().rho));
  f.meta.emplace_back("completed", r.completed ? "yes" : "no, stopped: " + r.stop_reason);
  f.meta.emplace_back("wall_seconds", fmt::format("{:.1f}", r.wall_seconds));
  f.meta.emplace_back("forces", "full-sphere face force = 4 x the octant reaction; stress = force / "
                                "current full face area; compression positive");
  const auto checks = fe_checks(r, o);
  f.meta.emplace_back("check_storakers",
                      fmt::format("F_FE / F_Storakers = {:.3f} at u/R = {:.4f} (below 1 mostly from the closed form itself; finite E and mesh a few %, bench/logs/fe-mesh-2026-12-16.txt)",
                                  checks.storakers_ratio, checks.storakers_at));
  if (iso)
    f.meta.emplace_back("check_faces", fmt::format("face forces agree within {:.2f} % (max spread "
                                                   "above rho 0.55)",
                                                   100 * checks.face_spread));
  f.meta.emplace_back("seed", "none (deterministic mesh and solver)");
  f.columns = {"rho", "sxx_MPa", "syy_MPa", "szz_MPa", "p_MPa", "Fx_N", "Fy_N", "Fz_N", "step_time"};
  for (const auto& i : r.increments)
    f.rows.push_back({i.rho, i.sxx * 1e-6, i.syy * 1e-6, i.szz * 1e-6,
                      (i.sxx + i.syy + i.szz) / 3 * 1e-6, i.fx, i.fy, i.fz, i.time});
  return f;
}

}  // namespace densa::unitcell::fe
