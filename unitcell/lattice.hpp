#pragma once
// Lattices of equal spheres for the unit-cell compactions. Each is a Bravais lattice, so under
// a diagonal (affine) strain every sphere has the same neighbourhood: one sphere and its contact
// set with its own images describe the whole packing exactly. Geometry is given on the
// conventional cubic cell of edge a (basis spheres per cell), touching at the start.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dem/common/names.hpp"

namespace densa::unitcell {

enum class Lattice { sc, bcc, fcc };

inline constexpr std::array<Named<Lattice>, 3> kLatticeNames{
    {{"sc", Lattice::sc}, {"bcc", Lattice::bcc}, {"fcc", Lattice::fcc}}};

struct LatticeInfo {
  Lattice kind;
  std::string_view name;
  int basis;                     // spheres per conventional cubic cell
  double edge_over_radius;       // touching edge a / R: 2, 4/sqrt(3), 2 sqrt(2)
  // Candidate contacts: one of each +-l pair of the first two neighbour shells, as branch
  // vectors in units of the cell edge. The second shell is apart at the start and touches
  // only on strongly anisotropic paths (BCC closed die from rho 0.786).
  std::vector<Eigen::Vector3d> contacts;
  std::vector<std::string> labels;  // one per contact: direction of 2u, 'm' for minus ("1m10")
  // Third-shell branch vectors: they must stay out of contact on any path computed here.
  std::vector<Eigen::Vector3d> third_shell;
  // The basis: offsets of the cell's spheres in units of the edge ((0,0,0) first).
  std::vector<Eigen::Vector3d> offsets;

  // Solid fraction of the touching lattice: SC pi/6, BCC pi sqrt(3)/8, FCC pi/(3 sqrt(2)).
  double touching_density() const;
};

const LatticeInfo& lattice_info(Lattice k);

// A periodic block of n x n x n conventional cells of touching spheres, as plain data (centres,
// radius, edge) so that the unit cell does not depend on the DEM's packing type.
struct LatticeBlock {
  std::vector<Eigen::Vector3d> centres;  // in [0, edge)^3, the unit of `radius`
  double radius = 0.0;
  double edge = 0.0;  // cube edge, n a with a = edge_over_radius R; periodic on every axis
};

// Centres a ((i, j, k) + (1/4, 1/4, 1/4) + b) for each cell (i, j, k) and basis offset b, in
// that order: the quarter shift keeps every sphere off the box faces. Throws InputError for
// cells < 1 or radius not in (0, inf).
LatticeBlock lattice_block(Lattice k, int cells, double radius);
std::optional<Lattice> lattice_from_name(std::string_view name);
std::string lattice_names();  // "sc, bcc, fcc"

}  // namespace densa::unitcell
