#include "apps/calibrate/calibrate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "apps/validate/pipeline.hpp"
#include "apps/validate/references.hpp"
#include "dem/common/error.hpp"
#include "dem/common/interpolate.hpp"
#include "dem/engine/engine.hpp"
#include "dem/io/coeffs_file.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/material_db.hpp"
#include "fit/report.hpp"

namespace densa::apps::calibrate {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string mesh_text(double f) {
  const double n = 1.0 / f;
  return std::abs(n - std::round(n)) < 1e-9 ? fmt::format("R/{}", std::lround(n)) : fmt::format("{:.6g}", f);
}

std::string full(double v) { return fmt::format("{:.17g}", v); }

// Every input of a stage, as text: a stage recorded under the same text is reused.
std::string material_key(const Material& m) {
  return fmt::format("sigma0 {} m {} E {} nu {} density {}", full(m.sigma0), full(m.m),
                     full(m.young), full(m.poisson), full(m.density));
}
std::string describe_key(const laws::Description& d) {
  std::string s;
  for (const auto& [k, v] : d) s += k + "=" + v + "; ";
  return s;
}

// OUT/state.json: what each finished stage found, under the text of its inputs.
class StageState {
 public:
  explicit StageState(std::string file) : file_(std::move(file)) {
    std::ifstream in(file_);
    if (!in) return;
    try {
      in >> j_;
    } catch (const nlohmann::json::exception&) {
      std::fprintf(stderr, "densa calibrate: %s is damaged; every stage runs again\n", file_.c_str());
      j_ = nlohmann::json::object();
    }
    if (!j_.is_object()) j_ = nlohmann::json::object();
  }
  const nlohmann::json* find(const std::string& key) const {
    const auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  void put(const std::string& key, nlohmann::json value) {
    j_[key] = std::move(value);
    io::write_text_atomic(file_, j_.dump(1));
  }

 private:
  std::string file_;
  nlohmann::json j_ = nlohmann::json::object();
};

// Progress lines from the FE runs, which may run at once: one at a time, each run at most every
// 10 s, with the time left from the step time so far (the solver slows near full density, so
// it is a lower bound).
class FeProgressPrinter {
 public:
  unitcell::fe::FeProgress for_run(std::string label) {
    return [this, label, last = -1e9, t_last = 2.0](double t, double seconds) mutable {
      if (t < t_last) last = -1e9;  // the next run of the study (retry or mesh study)
      t_last = t;
      if (seconds - last < 10.0 || t < 0.02) return;
      last = seconds;
      std::lock_guard lock(mutex_);
      std::fprintf(stderr, "densa calibrate: FE %s: step time %.2f after %.0f s, about %.0f s left in this run\n",
                   label.c_str(), t, seconds, seconds * (1 - t) / t);
    };
  }

 private:
  std::mutex mutex_;
};

std::string material_flags(const CalibrationReport& r) {
  return fmt::format("--materials {} --material {}", r.materials_file, r.options.name);
}

// 1. The FE references, a chain (main run, retries, mesh study) per path, `jobs` at once.
void fe_stage(CalibrationReport& r) {
  const auto& opt = r.options;
  fs::create_directories(fs::path(opt.out) / "fe");
  FeProgressPrinter printer;
  const PathKind paths[2] = {PathKind::isostatic, PathKind::die};
  r.fe.resize(2);
  std::exception_ptr failure[2];
  auto max_increment = [&](PathKind path) {
    return opt.max_increment > 0 ? opt.max_increment : unitcell::fe::default_max_increment(path);
  };
  auto chain = [&](int i) {
    try {
      unitcell::fe::FeOptions o;
      o.material = opt.material;
      o.material.name = opt.name;
      o.path = paths[i];
      o.rho_max = opt.fe_rho_max;
      o.mesh_fraction = opt.mesh_fraction;
      o.max_increment = max_increment(o.path);
      o.work_dir = opt.work_dir;
      o.threads = opt.threads;
      o.mesher = opt.mesher;
      unitcell::fe::FeStudyOptions so{opt.retries, opt.study_fraction};
      const std::string p(path_name(paths[i]));
      r.fe[i].path = paths[i];
      r.fe[i].study = unitcell::fe::run_fe_study(o, so, false, printer.for_run(p));
    } catch (...) {
      failure[i] = std::current_exception();
    }
  };
  if (opt.jobs >= 2) {
    std::thread die(chain, 1);
    chain(0);
    die.join();
  } else {
    chain(0);
    chain(1);
  }
  for (auto& f : failure)
    if (f) std::rethrow_exception(f);
  for (auto& c : r.fe) {
    const std::string p(path_name(c.path));
    c.file = (fs::path(opt.out) / "fe" / fmt::format("{}_sc_{}.csv", opt.name, p)).string();
    const auto& s = c.study;
    c.command = fmt::format("densa fe-reference {} --path {} --rho-max {} --mesh-size {} --mesh-study {} "
                            "--max-increment {} --retries {} --work-dir {} --out {}",
                            material_flags(r), p, opt.fe_rho_max, mesh_text(opt.mesh_fraction),
                            mesh_text(opt.study_fraction), max_increment(c.path), opt.retries, opt.work_dir, c.file);
    auto f = unitcell::fe::fe_study_curve(s, r.provenance);
    f.meta.emplace_back("same_as", c.command);
    io::write_curve_file(c.file, f);
    if (s.coarse) {
      const auto fc = unitcell::fe::fe_curve(*s.coarse, s.coarse_options(), r.provenance);
      io::write_curve_file((fs::path(opt.out) / "fe" / fmt::format("{}_sc_{}_mesh_study.csv", opt.name, p)).string(), fc);
    }
    std::fprintf(stderr, "densa calibrate: FE %s: to rho %.4f (%s), mesh uncertainty %.1f %% -> %s\n",
                 p.c_str(), s.result.increments.back().rho, s.from_cache() ? "reused from the FE cache" : "computed",
                 100 * s.mesh_difference, c.file.c_str());
  }
}

// 2. The per-material fit on both curves.
void fit_stage(CalibrationReport& r) {
  const auto& opt = r.options;
  for (const auto& c : r.fe) r.references.push_back(fit::read_reference_curve(c.file));
  validate::sort_references(r.references);
  auto& fo = r.fit_options;
  fo.multistart = opt.multistart;
  fo.seed = opt.seed;
  fo.axial_weight = opt.axial_weight;
  fo.lateral_weight = opt.lateral_weight;
  fo.volume_conserving = opt.volume_conserving;
  fo.fit_surface_fraction = opt.volume_conserving;
  std::fprintf(stderr, "densa calibrate: fitting the Harthong law on the two FE curves\n");
  r.fit = fit::fit(r.references, fo);
  r.coeffs_file = (fs::path(opt.out) / "coeffs.json").string();
  io::write_text_atomic(r.coeffs_file, fit::coeffs_json(r.fit, fo, r.references, r.provenance));
  io::write_text_atomic((fs::path(opt.out) / "fit.txt").string(), fit::summary_text(r.fit, fo, r.references));
  fit::plot_fit((fs::path(opt.out) / "fit.png").string(), r.fit, fo, r.references);
  r.fit_command = fmt::format("densa fit --data {} {} --multistart {} --seed {} --axial-weight {} "
                              "--lateral-weight {}{} --out {}",
                              r.fe[0].file, r.fe[1].file, opt.multistart, opt.seed, opt.axial_weight,
                              opt.lateral_weight,
                              opt.volume_conserving ? " --volume-conserving --fit-surface-fraction" : "",
                              r.coeffs_file);
  r.law.kind = laws::kind_of<laws::Harthong>;
  r.law.coeffs = fit::coeffs_from_parameters(r.fit.mode, r.fit.x.data(), opt.material.m);
  r.law.coeffs_source = "file " + r.coeffs_file;
  r.law.volume_conserving = opt.volume_conserving;
  r.law.surface_fraction = r.fit.surface_fraction;
  r.law.validate();
  // The material and its coefficients, read back from the file written, for the other commands.
  const auto coeffs = io::read_coeffs_file(r.coeffs_file);
  io::save_material(r.materials_file, opt.name, opt.material, &coeffs);
  r.materials_command = fmt::format("densa compact --packing P.txt {} --law harthong{} --path die --rho-max 0.95 --out dem.csv",
                                    material_flags(r), opt.volume_conserving ? " --volume-conserving" : "");
  std::fprintf(stderr, "densa calibrate: coefficients -> %s and %s [%s.harthong]\n", r.coeffs_file.c_str(),
               r.materials_file.c_str(), opt.name.c_str());
}

// 5. The fit's error per path and band against the tolerance.
void trust_stage(CalibrationReport& r) {
  for (std::size_t c = 0; c < r.references.size(); ++c) {
    const auto& ref = r.references[c];
    const auto& fe = ref.path == PathKind::isostatic ? r.fe[0] : r.fe[1];
    const double tol = std::max(r.options.tolerance, fe.study.mesh_difference);
    for (const auto& b : r.fit.fitted_error[c].bands)
      if (b.count > 0)
        r.trust.push_back({std::string(path_name(ref.path)), b.band, b.count, b.rms, b.max, tol});
    const auto& lat = r.fit.fitted_error[c].lateral;
    if (lat.count > 0)
      r.trust.push_back({std::string(path_name(ref.path)), "lateral (sxx+syy)/2", lat.count, lat.rms, lat.max, tol});
  }
}

nlohmann::json curve_json(const validate::DemCurve& c) {
  return {{"rho", c.rho}, {"szz_wall", c.szz_wall}, {"lateral_wall", c.lateral_wall}, {"szz", c.szz},
          {"p", c.p}, {"coordination", c.coordination}, {"inertial_number", c.inertial_number}};
}
validate::DemCurve curve_from(const nlohmann::json& j) {
  validate::DemCurve c;
  j.at("rho").get_to(c.rho);
  j.at("szz_wall").get_to(c.szz_wall);
  j.at("lateral_wall").get_to(c.lateral_wall);
  j.at("szz").get_to(c.szz);
  j.at("p").get_to(c.p);
  j.at("coordination").get_to(c.coordination);
  j.at("inertial_number").get_to(c.inertial_number);
  return c;
}

// 3. BCC and FCC lattice blocks with the fitted law against the unit cell.
bool lattice_stage(CalibrationReport& r, StageState& state) {
  const auto& opt = r.options;
  bool reused = true;
  for (auto lat : {unitcell::Lattice::bcc, unitcell::Lattice::fcc}) {
    const std::string key = fmt::format("lattice {} radius_mm {} rho_max {} | {} | {}",
                                        unitcell::lattice_info(lat).name, full(opt.radius_mm),
                                        full(opt.dem_rho_max), material_key(opt.material),
                                        describe_key(r.law.key(opt.material)));
    validate::LatticeCheck lc;
    lc.lattice = std::string(unitcell::lattice_info(lat).name);
    if (unitcell::lattice_info(lat).touching_density() + 0.03 > opt.dem_rho_max) {
      // The block would not reach a compacted state inside the FE's range: not run (spheres 0).
    } else if (const auto* j = state.find(key)) {
      lc = {j->at("lattice"), j->at("spheres"), j->at("steps"), j->at("max_deviation"), j->at("final_density")};
    } else {
      std::fprintf(stderr, "densa calibrate: unit-cell check, %s block\n", unitcell::lattice_info(lat).name.data());
      lc = validate::check_lattice(lat, r.law, opt.material, opt.radius_mm, opt.dem_rho_max);
      reused = false;
      state.put(key, {{"lattice", lc.lattice}, {"spheres", lc.spheres}, {"steps", lc.steps},
                      {"max_deviation", lc.max_deviation}, {"final_density", lc.final_density}});
    }
    r.lattices.push_back(lc);
  }
  return reused;
}

// 4. Random packings on both paths with the fitted law.
void dem_stage(CalibrationReport& r, StageState& state) {
  const auto& opt = r.options;
  for (const auto& c : r.fe) {
    std::vector<double> rho, szz;
    for (const auto& q : c.study.result.increments) {
      rho.push_back(q.rho);
      szz.push_back(q.szz * 1e-6);
    }
    std::vector<double> at;
    for (double d : r.densities) at.push_back(interpolate(rho, szz, d));
    r.fe_szz_at[c.path == PathKind::isostatic ? 0 : 1] = at;
  }
  const int runs = 2 * opt.seeds;
  const auto t0 = Clock::now();
  int done = 0, computed = 0;
  for (PathKind kind : {PathKind::isostatic, PathKind::die}) {
    for (int k = 0; k < opt.seeds; ++k) {
      const int seed = static_cast<int>(opt.seed) + k;
      const auto [packing, pf] = validate::seed_packing(opt.count, opt.radius_mm, opt.box_mm, seed, opt.out, r.provenance);
      engine::CompactionOptions o;
      o.loading = kind;
      o.rho_max = opt.dem_rho_max;
      o.strain_per_step = opt.strain_per_step;
      o.progress_seconds = 0;
      DemCheck d;
      d.path = std::string(path_name(kind));
      d.seed = seed;
      d.packing_file = pf;
      d.command = fmt::format("densa compact --packing {} {} --law harthong{} --path {} --rho-max {} "
                              "--strain-per-step {} --out dem_{}_seed{}.csv",
                              pf, material_flags(r), opt.volume_conserving ? " --volume-conserving" : "",
                              d.path, opt.dem_rho_max, opt.strain_per_step, d.path, seed);
      const std::string key = fmt::format("dem packing {} {} {} seed {} | {} | {} | {}", opt.count,
                                          full(opt.radius_mm), full(opt.box_mm), seed,
                                          material_key(opt.material), describe_key(r.law.key(opt.material)),
                                          describe_key(o.describe()));
      if (const auto* j = state.find(key)) {
        d.curve = curve_from(j->at("curve"));
        d.steps = j->at("steps");
        d.rho_capped_steps = j->at("rho_capped_steps");
        d.seconds = j->at("seconds");
        d.reused = true;
      } else {
        const auto res = engine::run_compaction(packing, opt.material, r.law, o);
        d.curve = validate::dem_curve(res);
        d.steps = res.steps;
        d.rho_capped_steps = res.rho_cap_steps;
        d.seconds = res.wall_seconds;
        state.put(key, {{"curve", curve_json(d.curve)}, {"steps", d.steps},
                        {"rho_capped_steps", d.rho_capped_steps}, {"seconds", d.seconds}});
        ++computed;
      }
      for (double at : r.densities) d.szz_at.push_back(interpolate(d.curve.rho, d.curve.szz_wall, at));
      ++done;
      const double el = seconds_since(t0);
      std::fprintf(stderr, "densa calibrate: DEM check %d/%d (%s, seed %d)%s, about %.0f s left\n", done,
                   runs, d.path.c_str(), seed, d.reused ? " reused" : "",
                   computed ? el / done * (runs - done) : 0.0);
      r.dem.push_back(std::move(d));
    }
  }
}

template <class F>
void timed(CalibrationReport& r, const char* stage, F&& f) {
  const auto t0 = Clock::now();
  f();
  r.stages.push_back({stage, seconds_since(t0), false});
}

}  // namespace

void check_material(const Material& m, double mesh_fraction) {
  m.validate();
  if (!(m.m > 1.0))
    throw InputError(fmt::format("material '{}': m = {} must be > 1 for calibration: the FE's "
                                 "hardening sigma0 eps^(1/m) meets the elastic line only for m > 1",
                                 m.name, m.m));
  if (!(m.poisson > 0.0 && m.poisson < 0.5))
    throw InputError(fmt::format("material '{}': nu = {} is outside (0, 0.5), the range of a metal "
                                 "powder the FE unit cell calibrates (0.5: incompressible, no "
                                 "elastic response)", m.name, m.poisson));
  // Fully plastic contact (Johnson, Contact Mechanics, sec. 6.5) at a/R = 40 Y / E*, Y = E eps_y,
  // E* = E / (2 (1 - nu^2)) for two equal spheres; the law fitted is the plastic one, so that
  // radius must be below the element size at the contact.
  const double eps_y = std::pow(m.sigma0 / m.young, m.m / (m.m - 1.0));
  const double a_plastic = 80.0 * (1.0 - m.poisson * m.poisson) * eps_y;
  if (a_plastic > mesh_fraction) {
    const double ratio_min = 1.0 / std::pow(mesh_fraction / (80.0 * (1.0 - m.poisson * m.poisson)), (m.m - 1.0) / m.m);
    throw InputError(fmt::format(
        "material '{}': E / sigma0 = {:.4g} is below the elastic-plastic range the FE unit cell "
        "resolves: the contact turns fully plastic only at a/R = 80 (1 - nu^2) (sigma0/E)^(m/(m-1)) = "
        "{:.3g}, larger than the element size {:.3g} R, so the first points of the FE curves are "
        "elastic-plastic and the plastic law cannot be calibrated on them (allowed: E / sigma0 >= "
        "{:.4g} at m = {}, nu = {}; docs/physics.md, \"Calibration\")",
        m.name, m.young / m.sigma0, a_plastic, mesh_fraction, ratio_min, m.m, m.poisson));
  }
}

void CalibrateOptions::validate() const {
  auto range = [](bool ok, const char* option, double v, const char* allowed) {
    if (!ok) throw InputError(fmt::format("{} = {} is outside the allowed range {}", option, v, allowed));
  };
  if (name.empty() || name == "custom")
    throw InputError("calibrate: --name NAME is needed for a custom material (its name in the materials file)");
  io::check_material_name(name, "calibrate: --name");
  range(fe_rho_max > 0.6 && fe_rho_max < 0.995, "--fe-rho-max", fe_rho_max, "(0.6, 0.995)");
  range(mesh_fraction >= 0.02 && mesh_fraction <= 0.5, "--mesh-size", mesh_fraction, "[R/50, R/2]");
  range(study_fraction > mesh_fraction && study_fraction <= 0.5, "--mesh-study", study_fraction,
        "(--mesh-size, R/2]: coarser than the main mesh");
  range(jobs >= 1 && jobs <= 64, "--jobs", jobs, "[1, 64]");
  range(threads >= 1 && threads <= 64, "--threads", threads, "[1, 64]");
  range(retries >= 0 && retries <= 4, "--retries", retries, "[0, 4]");
  range(max_increment >= 0 && max_increment <= 0.5, "--max-increment", max_increment, "[0, 0.5] (0: default)");
  range(multistart >= 0 && multistart <= 100, "--multistart", multistart, "[0, 100]");
  range(axial_weight > 0, "--axial-weight", axial_weight, "(0, inf)");
  range(lateral_weight >= 0, "--lateral-weight", lateral_weight, "[0, inf)");
  range(seeds >= 1 && seeds <= 20, "--seeds", seeds, "[1, 20]");
  range(count >= 8 && count <= 5000, "--count", count, "[8, 5000]");
  range(dem_rho_max > 0.6 && dem_rho_max < 0.99, "--dem-rho-max", dem_rho_max, "(0.6, 0.99)");
  range(strain_per_step > 0 && strain_per_step <= 1e-3, "--strain-per-step", strain_per_step, "(0, 1e-3]");
  range(tolerance > 0 && tolerance < 1, "--tolerance", tolerance, "(0, 1)");
  range(radius_mm > 0 && box_mm > 2 * radius_mm, "--box-mm", box_mm, "(2 radius, inf)");
  check_material(material, mesh_fraction);
}

CalibrationReport run_calibration(const CalibrateOptions& opt) {
  const auto t_start = Clock::now();
  opt.validate();
  CalibrationReport r;
  r.options = opt;
  r.provenance = io::provenance("densa calibrate", opt.command_line);
  r.provenance.emplace_back("seed", std::to_string(opt.seed));
  fs::create_directories(opt.out);
  r.materials_file = opt.materials_out.empty() ? (fs::path(opt.out) / "materials.toml").string() : opt.materials_out;
  // The material first, so that the FE commands of the report run as written.
  bool have = false;
  if (fs::exists(r.materials_file)) try {
      have = material_key(io::load_material(opt.name, r.materials_file)) == material_key(opt.material);
    } catch (const InputError&) {
    }
  if (!have) io::save_material(r.materials_file, opt.name, opt.material, nullptr);
  StageState state((fs::path(opt.out) / "state.json").string());

  timed(r, "FE references", [&] { fe_stage(r); });
  r.stages.back().reused = std::all_of(r.fe.begin(), r.fe.end(), [](const FeCurve& c) { return c.study.from_cache(); });
  timed(r, "fit", [&] { fit_stage(r); });
  trust_stage(r);
  // The DEM runs where both FE curves are, at the validation densities.
  double reach = opt.dem_rho_max;
  for (const auto& c : r.fe) reach = std::min(reach, c.study.result.increments.back().rho - 0.005);
  r.options.dem_rho_max = reach;
  for (double d : {0.7, 0.8, 0.85, 0.9, 0.95})
    if (d <= reach + 1e-9) r.densities.push_back(d);
  if (r.densities.empty()) r.densities.push_back(std::floor(reach * 100) / 100);
  bool lattices_reused = false;
  timed(r, "unit-cell check (BCC, FCC)", [&] { lattices_reused = lattice_stage(r, state); });
  r.stages.back().reused = lattices_reused;
  timed(r, "DEM check", [&] { dem_stage(r, state); });
  r.stages.back().reused = std::all_of(r.dem.begin(), r.dem.end(), [](const DemCheck& d) { return d.reused; });
  r.total_seconds = seconds_since(t_start);
  return r;
}

}  // namespace densa::apps::calibrate
