#pragma once
// Weighted (power, radical, Laguerre) Voronoi cells of spheres, weights R_i^2: the local solid
// fraction rho_i = (4/3 pi R_i^3) / V_i read by the Harthong law. The only file that includes
// CGAL is voronoi.cpp (regular triangulation, CGAL 5.5).
//
// Boundaries are exact: a periodic axis adds shifted images, a wall axis adds mirror images
// across its planes (the radical plane of a sphere and its mirror is the wall), so the cells of
// the particles tile the box and their volumes sum to it (checked to 1e-9). Images are added in
// shells until a certificate proves that no image left out can cut a real cell. The plain Regular_triangulation_3 with explicit images is used
// instead of CGAL's periodic class, whose weights must stay below L^2/64 (small cells fail).
#include <Eigen/Core>
#include <array>
#include <vector>

namespace densa::dem {

struct VoronoiBox {
  Eigen::Vector3d lo{0, 0, 0}, hi{1, 1, 1};
  std::array<bool, 3> periodic{true, true, true};  // false: rigid walls at lo and hi
};

struct VoronoiResult {
  std::vector<double> volume;   // power-cell volume per particle [m^3]
  std::vector<double> surface;  // its surface area [m^2] (bounds how fast it can shrink)
  double total = 0.0;          // their sum (equals the box volume)
  int images = 0;              // image points inserted
};

// Throws SimulationError when a cell is empty (a hidden sphere) or the cells cannot be closed.
VoronoiResult power_cells(const std::vector<Eigen::Vector3d>& centres,
                          const std::vector<double>& radii, const VoronoiBox& box);

}  // namespace densa::dem
