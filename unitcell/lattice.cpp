#include "unitcell/lattice.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>

#include <fmt/format.h>

#include "dem/common/error.hpp"

namespace densa::unitcell {
namespace {

// "1m10" for (1, -1, 0): the direction of 2u reduced by its gcd, 'm' for minus.
std::string label_of(const Eigen::Vector3d& u) {
  std::array<int, 3> v;
  for (int i = 0; i < 3; ++i) v[i] = static_cast<int>(std::lround(2.0 * u[i]));
  const int g = std::gcd(std::gcd(std::abs(v[0]), std::abs(v[1])), std::abs(v[2]));
  std::string s;
  for (int c : v) {
    if (c < 0) s += 'm';
    s += std::to_string(std::abs(c) / g);
  }
  return s;
}

// Lattice points u = n + b (n integer, b a basis offset) sorted into shells by |u|: shells 1
// and 2 are the contacts (one of each +-u pair), shell 3 the images that must stay apart.
LatticeInfo make(Lattice kind, std::string_view name, double edge_over_radius,
                 const std::vector<Eigen::Vector3d>& basis) {
  LatticeInfo info{kind, name, static_cast<int>(basis.size()), edge_over_radius, {}, {}, {}, basis};
  std::vector<Eigen::Vector3d> pts;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k)
        for (const auto& b : basis) {
          const Eigen::Vector3d u = Eigen::Vector3d(i, j, k) + b;
          if (u.norm() < 1e-12) continue;
          // one of each +-u pair: first non-zero component positive
          const double lead = std::abs(u.x()) > 1e-12 ? u.x() : std::abs(u.y()) > 1e-12 ? u.y() : u.z();
          if (lead > 0) pts.push_back(u);
        }
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.norm() < b.norm(); });
  std::vector<double> shells;
  for (const auto& u : pts)
    if (shells.empty() || u.norm() > shells.back() + 1e-9) shells.push_back(u.norm());
  for (const auto& u : pts) {
    if (std::abs(u.norm() - shells[0]) < 1e-9 || std::abs(u.norm() - shells[1]) < 1e-9) {
      info.contacts.push_back(u);
      info.labels.push_back(label_of(u));
    } else if (std::abs(u.norm() - shells[2]) < 1e-9) {
      info.third_shell.push_back(u);
    }
  }
  return info;
}

}  // namespace

double LatticeInfo::touching_density() const {
  const double a = edge_over_radius;  // with R = 1
  return basis * (4.0 / 3.0) * std::numbers::pi / (a * a * a);
}

const LatticeInfo& lattice_info(Lattice k) {
  static const std::array<LatticeInfo, 3> table{
      make(Lattice::sc, "sc", 2.0, {{0, 0, 0}}),
      make(Lattice::bcc, "bcc", 4.0 / std::sqrt(3.0), {{0, 0, 0}, {0.5, 0.5, 0.5}}),
      make(Lattice::fcc, "fcc", 2.0 * std::sqrt(2.0),
           {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}})};
  return table[static_cast<int>(k)];
}

LatticeBlock lattice_block(Lattice k, int cells, double radius) {
  if (cells < 1) throw InputError(fmt::format("lattice block: cells = {} must be >= 1", cells));
  if (!(radius > 0.0 && std::isfinite(radius)))
    throw InputError(fmt::format("lattice block: radius = {} must be in (0, inf)", radius));
  const auto& info = lattice_info(k);
  const double a = info.edge_over_radius * radius;
  LatticeBlock b{{}, radius, cells * a};
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int l = 0; l < cells; ++l)
        for (const auto& o : info.offsets)
          b.centres.push_back(a * (Eigen::Vector3d(i + 0.25, j + 0.25, l + 0.25) + o));
  return b;
}

std::optional<Lattice> lattice_from_name(std::string_view name) {
  return from_name(kLatticeNames, name);
}

std::string lattice_names() { return names_of(kLatticeNames); }

}  // namespace densa::unitcell
