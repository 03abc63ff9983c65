#include "unitcell/lattice.hpp"

#include <array>
#include <cmath>
#include <numbers>

namespace densa::unitcell {
namespace {

LatticeInfo make_sc() {
  return {Lattice::sc, "sc", 1, 2.0,
          {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
          {"x", "y", "z"},
          {{1, 1, 0}, {1, -1, 0}, {1, 0, 1}, {1, 0, -1}, {0, 1, 1}, {0, 1, -1}}};
}

LatticeInfo make_bcc() {
  return {Lattice::bcc, "bcc", 2, 4.0 / std::sqrt(3.0),
          {{0.5, 0.5, 0.5}, {-0.5, 0.5, 0.5}, {0.5, -0.5, 0.5}, {0.5, 0.5, -0.5}},
          {"111", "m111", "1m11", "11m1"},
          {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
}

LatticeInfo make_fcc() {
  return {Lattice::fcc, "fcc", 4, 2.0 * std::sqrt(2.0),
          {{0.5, 0.5, 0}, {0.5, -0.5, 0}, {0.5, 0, 0.5}, {0.5, 0, -0.5}, {0, 0.5, 0.5},
           {0, 0.5, -0.5}},
          {"110", "1m10", "101", "10m1", "011", "01m1"},
          {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
}

}  // namespace

double LatticeInfo::touching_density() const {
  const double a = edge_over_radius;  // with R = 1
  return basis * (4.0 / 3.0) * std::numbers::pi / (a * a * a);
}

const LatticeInfo& lattice_info(Lattice k) {
  static const std::array<LatticeInfo, 3> table{make_sc(), make_bcc(), make_fcc()};
  return table[static_cast<int>(k)];
}

std::optional<Lattice> lattice_from_name(std::string_view name) {
  for (Lattice k : {Lattice::sc, Lattice::bcc, Lattice::fcc})
    if (lattice_info(k).name == name) return k;
  return std::nullopt;
}

std::string lattice_names() { return "sc, bcc, fcc"; }

}  // namespace densa::unitcell
