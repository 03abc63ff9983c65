#include "unitcell/fe/fe_reference.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <regex>
#include <sstream>

#include "dem/error.hpp"
#include "dem/laws/storakers.hpp"

namespace densa::fe {
namespace fs = std::filesystem;
namespace {

constexpr double kBlockWidth = 1.05;      // block covers [0, 1.05 R] in the face plane
constexpr double kBlockThickness = 0.25;  // x R
constexpr int kBlockCells = 4;            // elements per side of a block

double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// Face displacements at the end of the step (t = 1), per axis.
std::array<double, 3> final_displacements(const FeOptions& o) {
  const double R = o.radius_mm, V = sphere_volume(R);
  if (o.path == unitcell::PathKind::isostatic) {
    const double L = std::cbrt(V / o.rho_max);
    return {R - L / 2, R - L / 2, R - L / 2};
  }
  const double lz = V / (o.rho_max * 4 * R * R);
  return {0.0, 0.0, R - lz / 2};
}

// Relative density at step time t (linear), and the displacement amplitude that gives it.
double density_at(const FeOptions& o, double t) {
  return std::numbers::pi / 6 + t * (o.rho_max - std::numbers::pi / 6);
}
double amplitude_at(const FeOptions& o, double t) {
  const double R = o.radius_mm, V = sphere_volume(R), rho = density_at(o, t);
  const auto d = final_displacements(o);
  if (o.path == unitcell::PathKind::isostatic) return (R - std::cbrt(V / rho) / 2) / d[0];
  return (R - V / (rho * 4 * R * R) / 2) / d[2];
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Block {
  int axis;                     // the axis its face is normal to
  std::vector<Eigen::Vector3d> nodes;
  std::vector<std::array<int, 8>> hexes;  // 0-based local node indices, C3D8 order
  std::vector<int> back;        // local nodes on the driven back face
};

// A block on face `axis`: local (xi, eta, zeta) = a right-handed cyclic permutation of (x,y,z)
// with zeta along `axis`; the face towards the sphere is zeta = R (C3D8 face S1).
Block make_block(int axis, double R) {
  Block b{axis, {}, {}, {}};
  const int n = kBlockCells;
  const int ax_xi = (axis + 1) % 3, ax_eta = (axis + 2) % 3;
  auto id = [&](int i, int j, int k) { return (k * (n + 1) + j) * (n + 1) + i; };
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        Eigen::Vector3d x;
        x[ax_xi] = kBlockWidth * R * i / n;
        x[ax_eta] = kBlockWidth * R * j / n;
        x[axis] = R + kBlockThickness * R * k;
        b.nodes.push_back(x);
        if (k == 1) b.back.push_back(id(i, j, k));
      }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      b.hexes.push_back({id(i, j, 0), id(i + 1, j, 0), id(i + 1, j + 1, 0), id(i, j + 1, 0),
                         id(i, j, 1), id(i + 1, j, 1), id(i + 1, j + 1, 1), id(i, j + 1, 1)});
  return b;
}

void write_ids(std::string& s, const std::vector<int>& ids) {
  for (std::size_t i = 0; i < ids.size(); ++i)
    s += fmt::format("{}{}", ids[i], (i % 8 == 7 || i + 1 == ids.size()) ? "\n" : ", ");
}

}  // namespace

void FeOptions::validate() const {
  material.validate();
  if (path != unitcell::PathKind::isostatic && path != unitcell::PathKind::die)
    throw InputError("fe-reference: path must be isostatic or die");
  const double rho_start = std::numbers::pi / 6;
  if (!(rho_max > rho_start && rho_max < 0.995))
    throw InputError(fmt::format("fe-reference: rho-max = {} is outside the allowed range ({:.4f}, "
                                 "0.995): the cell starts at pi/6 and the FE sphere cannot fill "
                                 "it completely",
                                 rho_max, rho_start));
  if (!(radius_mm > 0)) throw InputError("fe-reference: radius must be > 0");
  if (!(mesh_fraction >= 0.02 && mesh_fraction <= 0.5))
    throw InputError(fmt::format("fe-reference: mesh size = {} R is outside [0.02, 0.5] R",
                                 mesh_fraction));
  if (!(penalty_factor > 0 && block_factor >= 10))
    throw InputError("fe-reference: penalty factor must be > 0 and block factor >= 10");
  if (!(min_increment > 0 && min_increment <= initial_increment && initial_increment <= max_increment &&
        max_increment <= 1))
    throw InputError("fe-reference: increments must satisfy 0 < min <= initial <= max <= 1");
  if (hardening_points < 2 || !(max_strain > 0.1))
    throw InputError("fe-reference: hardening table needs >= 2 points up to a strain > 0.1");
  if (threads < 1) throw InputError("fe-reference: threads must be >= 1");
}

std::string FeOptions::cache_key() const {
  const std::string s = fmt::format(
      "{:.10g}|{:.10g}|{:.10g}|{:.10g}|{}|{:.10g}|{:.10g}|{:.10g}|{:.10g}|{:.10g}|{:.10g}|{:.10g}|"
      "{:.10g}|{}|{:.10g}|v3",
      material.sigma0, material.m, material.young, material.poisson,
      path == unitcell::PathKind::isostatic ? "iso" : "die", rho_max, radius_mm, mesh_fraction,
      penalty_factor, block_factor, initial_increment, min_increment, max_increment,
      hardening_points, max_strain);
  return fmt::format("{:016x}", std::hash<std::string>{}(s));
}

std::string calculix_deck(const OctantMesh& mesh, const FeOptions& o) {
  const double R = o.radius_mm, E = o.material.young * 1e-6, nu = o.material.poisson;
  const double s0 = o.material.sigma0 * 1e-6, m = o.material.m;
  std::string s = fmt::format(
      "*HEADING\nDensa FE unit cell: 1/8 sphere R={} mm, {} to rho {}, sigma0={} MPa m={} E={} MPa "
      "nu={}\n",
      R, o.path == unitcell::PathKind::isostatic ? "isostatic" : "closed die", o.rho_max, s0, m, E,
      nu);
  const int n_sphere = static_cast<int>(mesh.nodes.size());
  s += "*NODE\n";
  for (int i = 0; i < n_sphere; ++i)
    s += fmt::format("{}, {:.12g}, {:.12g}, {:.12g}\n", i + 1, mesh.nodes[i].x(), mesh.nodes[i].y(),
                     mesh.nodes[i].z());
  std::vector<Block> blocks;
  std::vector<int> offset;
  int next = n_sphere;
  for (int a = 0; a < 3; ++a) {
    blocks.push_back(make_block(a, R));
    offset.push_back(next);
    for (const auto& x : blocks.back().nodes)
      s += fmt::format("{}, {:.12g}, {:.12g}, {:.12g}\n", ++next, x.x(), x.y(), x.z());
  }
  s += "*ELEMENT, TYPE=C3D10, ELSET=SPHERE\n";
  for (std::size_t e = 0; e < mesh.tets.size(); ++e) {
    s += fmt::format("{}", e + 1);
    for (int k = 0; k < 10; ++k) s += fmt::format(", {}", mesh.tets[e][k] + 1);
    s += "\n";
  }
  int elem = static_cast<int>(mesh.tets.size());
  std::string master;
  s += "*ELEMENT, TYPE=C3D8, ELSET=BLOCKS\n";
  for (int a = 0; a < 3; ++a)
    for (const auto& h : blocks[a].hexes) {
      s += fmt::format("{}", ++elem);
      for (int k = 0; k < 8; ++k) s += fmt::format(", {}", h[k] + offset[a] + 1);
      s += "\n";
      master += fmt::format("{}, S1\n", elem);
    }
  const char* sym[3] = {"SYMX", "SYMY", "SYMZ"};
  const char* back[3] = {"BX", "BY", "BZ"};
  for (int a = 0; a < 3; ++a) {
    s += fmt::format("*NSET, NSET={}\n", sym[a]);
    std::vector<int> ids;
    for (int i : mesh.symmetry_nodes[a]) ids.push_back(i + 1);
    write_ids(s, ids);
    s += fmt::format("*NSET, NSET={}\n", back[a]);
    ids.clear();
    for (int i : blocks[a].back) ids.push_back(i + offset[a] + 1);
    write_ids(s, ids);
  }
  s += "*SURFACE, NAME=SSPHERE, TYPE=ELEMENT\n";
  for (const auto& [t, f] : mesh.sphere_faces) s += fmt::format("{}, S{}\n", t + 1, f);
  s += "*SURFACE, NAME=SBLOCKS, TYPE=ELEMENT\n" + master;
  // Hardening sigma0 eps^(1/m) above the elastic line: initial yield where they meet,
  // eps_y = (sigma0/E)^(m/(m-1)); plastic strain = total - sigma/E.
  s += fmt::format("*MATERIAL, NAME=POWDER\n*ELASTIC\n{:.10g}, {:.10g}\n*PLASTIC\n", E, nu);
  const double eps_y = std::pow(s0 / E, m / (m - 1.0));
  for (int i = 0; i < o.hardening_points; ++i) {
    const double eps = eps_y * std::pow(o.max_strain / eps_y, double(i) / (o.hardening_points - 1));
    const double sig = s0 * std::pow(eps, 1.0 / m);
    s += fmt::format("{:.10g}, {:.10g}\n", sig, i == 0 ? 0.0 : std::max(0.0, eps - sig / E));
  }
  s += fmt::format("*MATERIAL, NAME=STIFF\n*ELASTIC\n{:.10g}, 0.3\n", o.block_factor * E);
  s += "*SOLID SECTION, ELSET=SPHERE, MATERIAL=POWDER\n";
  s += "*SOLID SECTION, ELSET=BLOCKS, MATERIAL=STIFF\n";
  s += fmt::format("*SURFACE INTERACTION, NAME=FRICTIONLESS\n*SURFACE BEHAVIOR, "
                   "PRESSURE-OVERCLOSURE=LINEAR\n{:.10g}\n",
                   o.penalty_factor * E / (o.mesh_fraction * R));
  s += "*CONTACT PAIR, INTERACTION=FRICTIONLESS, TYPE=SURFACE TO SURFACE\nSSPHERE, SBLOCKS\n";
  s += "*BOUNDARY\nSYMX, 1, 1\nSYMY, 2, 2\nSYMZ, 3, 3\nBX, 2, 3\nBY, 1, 1\nBY, 3, 3\nBZ, 1, 2\n";
  const auto d = final_displacements(o);
  // Step time is made linear in density: the face displacement follows the amplitude
  // a(t) = u(rho(t)) / u(rho_max) with rho(t) = rho_start + t (rho_max - rho_start), so equal
  // increments close the pores evenly instead of crowding the last ones.
  s += "*AMPLITUDE, NAME=DENSITY\n";
  const int n_amp = 100;
  for (int i = 0; i <= n_amp; ++i) {
    const double t = double(i) / n_amp;
    s += fmt::format("{:.8g}, {:.12g}{}", t, amplitude_at(o, t), i % 4 == 3 || i == n_amp ? "\n" : ", ");
  }
  s += "*STEP, NLGEOM, INC=100000\n*STATIC\n";
  s += fmt::format("{:.6g}, 1.0, {:.6g}, {:.6g}\n", o.initial_increment, o.min_increment,
                   o.max_increment);
  // More cutbacks per increment than the default 5 before giving up (I_A = 12).
  s += "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n4, 8, 9, 16, 10, 4, , 12\n";
  s += fmt::format("*BOUNDARY, AMPLITUDE=DENSITY\nBX, 1, 1, {:.12g}\nBY, 2, 2, {:.12g}\nBZ, 3, 3, "
                   "{:.12g}\n",
                   -d[0], -d[1], -d[2]);
  for (int a = 0; a < 3; ++a) s += fmt::format("*NODE PRINT, NSET={}, TOTALS=ONLY\nRF\n", back[a]);
  s += "*END STEP\n";
  return s;
}

std::vector<DatTotals> parse_ccx_dat(const std::string& text) {
  // " total force (fx,fy,fz) for set BX and time  0.1000000E+00" then a line of three numbers.
  static const std::regex head(R"(total force \(fx,fy,fz\) for set (\S+) and time\s+(\S+))",
                               std::regex::icase);
  std::vector<DatTotals> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_search(line, m, head)) continue;
    DatTotals t{};
    t.set = m[1];
    t.time = std::stod(m[2]);
    std::string values;
    while (std::getline(in, values))
      if (values.find_first_not_of(" \t\r") != std::string::npos) break;
    std::istringstream v(values);
    if (!(v >> t.f[0] >> t.f[1] >> t.f[2]))
      throw InputError(fmt::format("CalculiX .dat: no force values after '{}'", line));
    out.push_back(t);
  }
  return out;
}

}  // namespace densa::fe

namespace densa::fe {

FeResult run_fe_reference(const FeOptions& o, bool verbose) {
  o.validate();
  if (std::system(fmt::format("command -v {} >/dev/null 2>&1", o.ccx).c_str()) != 0)
    throw InputError(fmt::format("fe-reference: CalculiX '{}' not found (apt-get install "
                                 "calculix-ccx)",
                                 o.ccx));
  FeResult r;
  const fs::path dir = fs::path(o.work_dir) / o.cache_key();
  r.work_dir = dir.string();
  r.job = "cell";
  fs::create_directories(dir);
  const fs::path dat = dir / "cell.dat", log = dir / "cell.log", done = dir / "finished";
  const auto t0 = std::chrono::steady_clock::now();
  if (fs::exists(done) && fs::exists(dat)) {
    r.from_cache = true;
    if (verbose) std::fprintf(stderr, "densa fe-reference: reusing the finished run in %s\n", r.work_dir.c_str());
  } else {
    fs::remove(done);
    if (verbose) std::fprintf(stderr, "densa fe-reference: meshing (Gmsh, size %.3g R)\n", o.mesh_fraction);
    const OctantMesh mesh = mesh_octant(o.radius_mm, o.mesh_fraction * o.radius_mm);
    std::ofstream(dir / "mesh_size") << mesh.nodes.size() << " " << mesh.tets.size() << "\n";
    {
      std::ofstream deck(dir / "cell.inp");
      deck << calculix_deck(mesh, o);
      if (!deck) throw InputError(fmt::format("fe-reference: cannot write {}", (dir / "cell.inp").string()));
    }
    fs::remove(dat);
    const std::string cmd = fmt::format(
        "cd '{}' && OMP_NUM_THREADS={} CCX_NPROC_EQUATION_SOLVER={} {} -i cell 2>&1", dir.string(),
        o.threads, o.threads, o.ccx);
    if (verbose)
      std::fprintf(stderr, "densa fe-reference: %zu nodes, %zu tetrahedra; running CalculiX in %s\n",
                   mesh.nodes.size(), mesh.tets.size(), r.work_dir.c_str());
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) throw SimulationError("fe-reference: cannot start CalculiX");
    std::ofstream logf(log);
    char buf[1024];
    static const std::regex total(R"(actual total time=\s*(\S+))");
    double last_print = -1.0;
    while (std::fgets(buf, sizeof buf, p)) {
      logf << buf;
      std::cmatch m;
      if (verbose && std::regex_search(buf, m, total)) {
        const double t = std::atof(m[1].first);
        const auto el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (t - last_print >= 0.05) {
          std::fprintf(stderr, "densa fe-reference: step time %.3f, %.0f s\n", t, el);
          last_print = t;
        }
      }
    }
    pclose(p);
    std::ofstream(done) << o.cache_key() << "\n";
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.from_cache && fs::exists(dir / "wall_seconds")) std::ifstream(dir / "wall_seconds") >> r.wall_seconds;
  else std::ofstream(dir / "wall_seconds") << r.wall_seconds << "\n";
  if (std::ifstream ms(dir / "mesh_size"); ms) ms >> r.nodes >> r.elements;
  const std::string log_text = read_file(log);
  {
    std::istringstream in(log_text);
    std::string line;
    while (std::getline(in, line)) {
      if (line.find("*ERROR") != std::string::npos) r.stop_reason = line;
      if (r.solver_version.empty() && line.find("Version") != std::string::npos)
        r.solver_version = "CalculiX " + line.substr(line.find("Version"));
    }
  }
  const auto totals = fs::exists(dat) ? parse_ccx_dat(read_file(dat)) : std::vector<DatTotals>{};
  const auto d = final_displacements(o);
  const double R = o.radius_mm, V = sphere_volume(R);
  std::map<double, FeIncrement> by_time;
  for (const auto& t : totals) {
    auto& inc = by_time[t.time];
    inc.time = t.time;
    const int axis = t.set == "BX" ? 0 : t.set == "BY" ? 1 : 2;
    // Reaction of the driven back face: minus the force the sphere puts on the octant face.
    (axis == 0 ? inc.fx : axis == 1 ? inc.fy : inc.fz) = -4.0 * t.f[axis];
  }
  for (auto& [time, inc] : by_time) {
    const double a = amplitude_at(o, time);
    const double L[3] = {2 * (R - a * d[0]), 2 * (R - a * d[1]), 2 * (R - a * d[2])};
    inc.rho = V / (L[0] * L[1] * L[2]);
    // N / mm^2 = MPa -> Pa
    inc.sxx = inc.fx / (L[1] * L[2]) * 1e6;
    inc.syy = inc.fy / (L[0] * L[2]) * 1e6;
    inc.szz = inc.fz / (L[0] * L[1]) * 1e6;
    r.increments.push_back(inc);
  }
  if (r.increments.empty())
    throw SimulationError(fmt::format("fe-reference: CalculiX converged no increment ({}); see {}",
                                      r.stop_reason.empty() ? "no message" : r.stop_reason,
                                      log.string()));
  r.completed = r.increments.back().time >= 1.0 - 1e-9;
  if (r.solver_version.empty()) r.solver_version = "CalculiX (version not printed)";
  return r;
}

}  // namespace densa::fe

namespace densa::fe {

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
  if (o.path == unitcell::PathKind::isostatic) {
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
  const bool iso = o.path == unitcell::PathKind::isostatic;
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
  f.meta.emplace_back("mesh", fmt::format("Gmsh, C3D10 second-order tetrahedra, size {} R; sphere: "
                                          "{} nodes, {} elements",
                                          o.mesh_fraction, r.nodes, r.elements));
  f.meta.emplace_back("contact", fmt::format("frictionless surface-to-surface penalty, linear "
                                             "pressure-overclosure slope {} E / element size; "
                                             "faces are C3D8 blocks of modulus {} E",
                                             o.penalty_factor, o.block_factor));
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
                      fmt::format("F_FE / F_Storakers = {:.3f} at u/R = {:.4f} (finite E lowers it)",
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

}  // namespace densa::fe
