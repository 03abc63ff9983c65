#include "unitcell/fe/calculix_deck.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <vector>

namespace densa::unitcell::fe {
namespace {

constexpr double kBlockWidth = 1.05;      // block covers [0, 1.05 R] in the face plane
constexpr double kBlockThickness = 0.25;  // x R
constexpr int kBlockCells = 4;            // elements per side of a block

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

std::string calculix_deck(const OctantMesh& mesh, const FeOptions& o) {
  const double R = o.radius_mm, E = o.material.young * 1e-6, nu = o.material.poisson;
  const double s0 = o.material.sigma0 * 1e-6, m = o.material.m;
  std::string s = fmt::format(
      "*HEADING\nDensa FE unit cell: 1/8 sphere R={} mm, {} to rho {}, sigma0={} MPa m={} E={} MPa "
      "nu={}\n",
      R, o.path == PathKind::isostatic ? "isostatic" : "closed die", o.rho_max, s0, m, E,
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
  // Penalty slope per element at the contact: K = factor E / h with h the size of the elements
  // that touch the faces, i.e. the contact size of a graded mesh (contact_element_fraction).
  // The slope is what keeps the overclosure a small fraction of one contact element; taking
  // the far size would make a refined contact 5x softer relative to its own elements.
  s += fmt::format("*SURFACE INTERACTION, NAME=FRICTIONLESS\n*SURFACE BEHAVIOR, "
                   "PRESSURE-OVERCLOSURE=LINEAR\n{:.10g}\n",
                   o.penalty_factor * E / (o.contact_element_fraction() * R));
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

}  // namespace densa::unitcell::fe
