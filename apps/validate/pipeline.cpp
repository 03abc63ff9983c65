#include "apps/validate/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>

#include "apps/common_options.hpp"
#include "dem/common/error.hpp"
#include "apps/validate/references.hpp"
#include "dem/engine/engine.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/packing_file.hpp"
#include "fit/report.hpp"
#include "unitcell/unit_cell.hpp"

namespace densa::apps::validate {
namespace fs = std::filesystem;
DemCurve dem_curve(const engine::CompactionResult& r) {
  DemCurve c;
  for (const auto& m : r.curve) {
    c.rho.push_back(m.density);
    c.szz_wall.push_back(0.5 * (m.wall_stress[4] + m.wall_stress[5]) * 1e-6);
    c.lateral_wall.push_back(0.25 * (m.wall_stress[0] + m.wall_stress[1] + m.wall_stress[2] + m.wall_stress[3]) * 1e-6);
    c.szz.push_back(m.love_weber[2] * 1e-6);
    c.p.push_back((m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3e6);
    c.coordination.push_back(m.coordination);
    c.inertial_number.push_back(m.inertial_number);
  }
  return c;
}

std::pair<Packing, std::string> seed_packing(int count, double radius_mm, double box_mm, int seed,
                                             const std::string& folder, const io::Meta& prov) {
  engine::PackOptions po;
  po.count = count;
  po.radius = radius_mm * 1e-3;
  po.box = Eigen::Vector3d::Constant(box_mm * 1e-3);
  po.seed = static_cast<unsigned>(seed);
  auto packing = engine::random_packing(po);
  const std::string pf = (fs::path(folder) / fmt::format("packing_{}_seed{}.txt", count, seed)).string();
  if (!fs::exists(pf)) io::write_packing_file(pf, packing, prov);
  return {std::move(packing), pf};
}

LatticeCheck check_lattice(unitcell::Lattice lat, const LawOptions& law, const Material& material,
                           double radius_mm, double rho_max) {
  const auto& info = unitcell::lattice_info(lat);
  const int cells = lat == unitcell::Lattice::sc ? 3 : 2;
  const auto block = unitcell::lattice_block(lat, cells, radius_mm * 1e-3);
  Packing p;
  p.centres = block.centres;
  p.radii.assign(block.centres.size(), block.radius);
  p.hi = Eigen::Vector3d::Constant(block.edge);
  p.periodic = {true, true, true};
  engine::CompactionOptions o;
  o.rho_max = rho_max;
  o.strain_per_step = 2e-5;
  o.progress_seconds = 0;
  const auto res = engine::run_compaction(p, material, law, o);
  std::vector<double> densities;
  for (std::size_t i = 1; i < res.curve.size(); ++i) densities.push_back(res.curve[i].density);
  const auto path = unitcell::path_through_densities("isostatic", {-1, -1, -1},
                                                     info.touching_density(), densities);
  unitcell::UnitCellOptions uo;
  uo.radius = block.radius;
  uo.lattice = lat;
  uo.volume_conserving = law.volume_conserving;
  uo.surface_fraction = law.surface_fraction;
  const auto uc = unitcell::compact<double>(uo, path, make_law_model(law, material));
  double worst = 0;
  for (std::size_t i = 2; i < res.curve.size(); ++i)
    worst = std::max(worst, std::abs(res.curve[i].love_weber[2] / uc.points[i].stress[2] - 1));
  return {std::string(info.name), p.centres.size(), res.steps, worst, res.curve.back().density};
}

namespace {

std::pair<Packing, std::string> seed_packing(const ValidationOptions& opt, int seed, const io::Meta& prov) {
  return validate::seed_packing(opt.count, opt.radius_mm, opt.box_mm, seed, opt.out, prov);
}

PathComparison compare_path(PathKind kind, std::size_t reference, const ValidationReport& rep) {
  const auto& opt = rep.options;
  const auto& ref = rep.references[reference];
  PathComparison pc;
  pc.path = std::string(path_name(kind));
  pc.reference = reference;
  std::vector<double> ref_mpa;
  for (double s : ref.szz) ref_mpa.push_back(s * 1e-6);
  for (double at : opt.densities) pc.fe_szz_at.push_back(interpolate(ref.rho, ref_mpa, at));
  // The lateral / axial ratio of the FE cell (its lateral faces' reaction), where it has one.
  std::vector<double> ref_ratio;
  for (std::size_t i = 0; i < ref.rho.size(); ++i)
    ref_ratio.push_back(ref.szz[i] > 0 ? ref.lateral(i) / ref.szz[i] : NAN);
  for (double at : opt.densities) pc.fe_ratio_at.push_back(interpolate(ref.rho, ref_ratio, at));
  for (const auto& lc : rep.laws) {
    LawOnPath lp;
    lp.law = lc.name;
    for (int seed = 1; seed <= opt.seeds; ++seed) {
      const auto [packing, pf] = seed_packing(opt, seed, rep.provenance);
      engine::CompactionOptions o;
      o.loading = kind;
      o.rho_max = opt.rho_max;
      o.strain_per_step = opt.strain_per_step;
      o.progress_seconds = 0;
      const auto r = engine::run_compaction(packing, rep.material, lc.law, o);
      SeedRun run{seed, pf, dem_curve(r), {}, {}, r.steps, r.wall_seconds};
      for (double at : opt.densities) {
        run.szz_at.push_back(interpolate(run.curve.rho, run.curve.szz_wall, at));
        const double lateral = interpolate(run.curve.rho, run.curve.lateral_wall, at);
        run.ratio_at.push_back(run.szz_at.back() > 0 ? lateral / run.szz_at.back() : NAN);
      }
      lp.steps += r.steps;
      lp.seconds += r.wall_seconds;
      lp.seeds.push_back(std::move(run));
      std::fprintf(stderr, "densa validate: %s %s seed %d: %ld steps, %.1f s\n", pc.path.c_str(),
                   lc.name.c_str(), seed, r.steps, r.wall_seconds);
    }
    for (std::size_t k = 0; k < opt.densities.size(); ++k) {
      std::vector<double> at_k;
      std::vector<double> ratio_k;
      for (const auto& run : lp.seeds) {
        at_k.push_back(run.szz_at[k]);
        ratio_k.push_back(run.ratio_at[k]);
      }
      lp.spread.push_back(spread(at_k));
      lp.ratio_spread.push_back(spread(ratio_k));
    }
    pc.laws.push_back(std::move(lp));
  }
  return pc;
}

LargeRun run_large(const ValidationReport& rep) {
  LargeRun lr;
  lr.count = rep.options.large;
  engine::PackOptions po;
  po.count = lr.count;
  po.radius = rep.options.radius_mm * 1e-3;
  po.density = 0.45;
  po.periodic = {true, true, true};
  const auto packing = engine::random_packing(po);
  for (const auto& lc : rep.laws) {
    engine::CompactionOptions o;
    o.rho_max = rep.options.rho_max;
    o.strain_per_step = 1e-5;
    o.threads = 2;
    o.progress_seconds = 30;
    const auto r = engine::run_compaction(packing, rep.material, lc.law, o);
    const auto c = dem_curve(r);
    LargeLaw ll{lc.name, c.rho, c.p, {}, r.steps, r.wall_seconds};
    for (double at : lr.densities) ll.p_at.push_back(interpolate(ll.rho, ll.p, at));
    lr.laws.push_back(std::move(ll));
    std::fprintf(stderr, "densa validate: %d spheres %s: %.0f s\n", lr.count, lc.name.c_str(), r.wall_seconds);
  }
  return lr;
}

// Single-action press cycles with the fitted law and particle friction, without and with
// die-wall friction, on the seeds' packings.
PressSection run_press(const ValidationReport& rep) {
  const auto& opt = rep.options;
  PressSection ps{rep.laws[2].name, opt.friction, {}};
  for (double mu_w : {0.0, opt.wall_friction}) {
    PressCase pc{mu_w, {}, 0, 0.0};
    for (int seed = 1; seed <= opt.seeds; ++seed) {
      const auto [packing, pf] = seed_packing(opt, seed, rep.provenance);
      engine::CompactionOptions o;
      o.loading = PathKind::die;
      o.single_action = true;
      o.cycle = true;
      o.rho_max = opt.rho_max;
      o.strain_per_step = opt.strain_per_step;
      o.friction = opt.friction;
      o.wall_friction = mu_w;
      o.progress_seconds = 0;
      const auto r = engine::run_compaction(packing, rep.material, rep.laws[2].law, o);
      if (!r.cycle.done)
        throw SimulationError(fmt::format("validate: the press cycle of seed {} (die-wall friction {}) stopped: {}",
                                          seed, mu_w, r.stop_reason));
      pc.seeds.push_back(r.cycle);
      pc.steps += r.steps;
      pc.seconds += r.wall_seconds;
      std::fprintf(stderr, "densa validate: press cycle, die-wall friction %g, seed %d: %ld steps, %.1f s\n",
                   mu_w, seed, r.steps, r.wall_seconds);
    }
    ps.cases.push_back(std::move(pc));
  }
  return ps;
}

// Reads the references and chooses the two compared with the DEM, before any output.
ReferenceRoles read_references(ValidationReport& rep) {
  const auto& opt = rep.options;
  const auto files = opt.data.empty() ? default_reference_files(opt.reference_material) : opt.data;
  for (const auto& f : files) rep.references.push_back(fit::read_reference_curve(f));
  sort_references(rep.references);
  return select_references(rep.references, opt.reference_material);
}

// Fits the Harthong law on every reference, writes coeffs.json, sets up the three laws.
void fit_and_set_laws(ValidationReport& rep) {
  std::fprintf(stderr, "densa validate: fitting the Harthong law on %zu reference curves\n",
               rep.references.size());
  rep.fit_options.multistart = 4;
  if (rep.options.volume_conserving) {
    rep.fit_options.volume_conserving = true;
    rep.fit_options.fit_surface_fraction = true;
    rep.fit_options.fit_density_exponent = true;  // the recipe of datasets/README.md
    rep.fit_options.lateral_weight = 2.0;
    rep.fit_options.rho_min = 0.6;
    rep.fit_options.rho_max = 0.97;
  }
  rep.fit = fit::fit(rep.references, rep.fit_options);
  rep.coeffs_file = (fs::path(rep.options.out) / "coeffs.json").string();
  io::write_text_atomic(rep.coeffs_file,
                        fit::coeffs_json(rep.fit, rep.fit_options, rep.references, rep.provenance));
  rep.laws.resize(3);
  rep.laws[0].name = "storakers";
  rep.laws[0].law.kind = laws::kind_of<laws::Storakers>;
  rep.laws[1].name = "harthong-published";
  rep.laws[2].name = rep.options.volume_conserving ? "harthong-fitted-volume-conserving" : "harthong-fitted";
  rep.laws[2].law.coeffs = fit::coeffs_from_parameters(rep.fit.mode, rep.fit.x.data(), rep.material.m);
  rep.laws[2].law.coeffs_source = "file " + rep.coeffs_file;
  rep.laws[2].law.volume_conserving = rep.options.volume_conserving;
  rep.laws[2].law.surface_fraction = rep.fit.surface_fraction;
}

}  // namespace

Spread spread(const std::vector<double>& values) {
  Spread s{0.0, INFINITY, -INFINITY, 0};
  for (double x : values)
    if (std::isfinite(x)) {
      s.mean += x;
      s.min = std::min(s.min, x);
      s.max = std::max(s.max, x);
      ++s.n;
    }
  if (s.n) s.mean /= s.n;
  return s;
}

ValidationReport run_validation(const ValidationOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  opt.validate();
  ValidationReport rep;
  rep.options = opt;
  rep.material = opt.material;
  rep.provenance = io::provenance("densa validate", opt.command_line);
  const auto roles = read_references(rep);
  fs::create_directories(opt.out);
  fit_and_set_laws(rep);
  rep.paths.push_back(compare_path(PathKind::isostatic, roles.isostatic, rep));
  rep.paths.push_back(compare_path(PathKind::die, roles.die, rep));
  for (auto lat : {unitcell::Lattice::sc, unitcell::Lattice::bcc, unitcell::Lattice::fcc})
    rep.lattices.push_back(check_lattice(lat, rep.laws[2].law, rep.material, opt.radius_mm, opt.rho_max));
  if (opt.large > 0) rep.large = run_large(rep);
  rep.press = run_press(rep);
  rep.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return rep;
}

}  // namespace densa::apps::validate
