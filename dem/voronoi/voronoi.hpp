#pragma once
// Weighted (power, radical, Laguerre) Voronoi cells of spheres, weights R_i^2: the local solid
// fraction rho_i = (4/3 pi R_i^3) / V_i read by the Harthong law. Two independent backends
// compute the same cells: voro++ (voro.cpp, the only file that includes it; the default: 4000
// cells in 36 ms against CGAL's 86, 50 against 83 with the derivatives) and a CGAL regular
// triangulation (voronoi.cpp, the only file that includes CGAL 5.5), which the tests hold
// against each other.
//
// Boundaries are exact. CGAL: a periodic axis adds shifted images, a wall axis adds mirror images
// across its planes (the radical plane of a sphere and its mirror is the wall), so the cells of
// the particles tile the box and their volumes sum to it (checked to 1e-9). Images are added in
// shells until a certificate proves that no image left out can cut a real cell. The plain Regular_triangulation_3 with explicit images is used
// instead of CGAL's periodic class, whose weights must stay below L^2/64 (small cells fail).
// voro++: walls are its container's faces, periodic axes its own images.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/common/error.hpp"
#include "dem/common/names.hpp"

namespace densa::voronoi {

enum class Backend { voro, cgal };
// --voronoi-backend and the provenance name them by this table.
inline constexpr std::array<Named<Backend>, 2> kBackends{{{"voro++", Backend::voro}, {"cgal", Backend::cgal}}};

struct VoronoiBox {
  Eigen::Vector3d lo{0, 0, 0}, hi{1, 1, 1};
  std::array<bool, 3> periodic{true, true, true};  // false: rigid walls at lo and hi
};

// A face of a power cell seen from its owner: the site across it is particle `other` or one of
// its images (bit a of `flip` set: mirrored across a wall of axis a, so its motion along a is
// reversed; periodic images move with the particle).
struct CellFace {
  int other = 0;
  std::uint8_t flip = 0;
  Eigen::Vector3d grad_other = Eigen::Vector3d::Zero();  // dV_owner / d(site across) [m^2]
};

// Checkpoint fields (dem/io/checkpoint.hpp).
template <class A>
void serialize(A& ar, CellFace& f) {
  ar.field(f.other);
  ar.field(f.flip);
  ar.field(f.grad_other);
}

// A cell with no volume: particle `particle` (an index into the centres given) is hidden by
// its neighbours. The engine adds the step and the particle's input index.
struct EmptyCellError : SimulationError {
  EmptyCellError(const std::string& what, std::size_t i) : SimulationError(what), particle(i) {}
  std::size_t particle;
};

// voro++'s cells did not sum to the box (power_cells falls back to CGAL, as it does when voro++
// finds an empty cell: CGAL's exact construction tells a hidden sphere from a lost cut).
struct NotTiledError : SimulationError {
  using SimulationError::SimulationError;
};

struct VoronoiResult {
  std::vector<double> volume;   // power-cell volume per particle [m^3]
  std::vector<double> surface;  // its surface area [m^2] (bounds how fast it can shrink)
  double total = 0.0;          // their sum (equals the box volume)
  // The backend whose cells these are: CGAL when voro++'s did not tile the box or one came out
  // empty (power_cells).
  Backend backend = Backend::voro;
  int images = 0;              // image points inserted
  double needed_margin = 0.0;  // the image layer the certificate asked for [m]
  // First derivatives of the volumes, for first_order_volume. With weights fixed, moving the
  // site of cell i by dx and the site across face f by dy changes V_i by
  //   sum_f (A_f / |d_f|) [(c_f - x_i) . dx - (c_f - y_f) . dy]
  // (A area, c centroid of the face, d = y - x): each radical plane moves along its normal by
  // the change of its power offset. grad_self = sum_f (A/|d|)(c - x), grad_other = -(A/|d|)(c - y).
  std::vector<Eigen::Vector3d> grad_self;  // dV_i / dx_i [m^2]
  std::vector<Eigen::Vector3d> grad_box;   // dV_i / de_a: every site carried by the box
                                           // stretch x_a -> lo_a + (1 + e_a)(x_a - lo_a) [m^3]
  std::vector<int> face_start;             // faces of particle i: [face_start[i], face_start[i+1])
  std::vector<CellFace> faces;
};

// Volume of cell i after the box stretched by (1 + e_a) along each axis (sites carried with
// it) and particle j moved u[j] off that affine map, to first order in e and u. The affine
// part is J V_i plus the first-order deviation from it, so that the result is exact for an
// isotropic strain of equal spheres (whose cells then scale with the box).
inline double first_order_volume(const VoronoiResult& t, std::size_t i, const Eigen::Vector3d& e,
                                 const std::vector<Eigen::Vector3d>& u) {
  const double J = (1 + e[0]) * (1 + e[1]) * (1 + e[2]);
  double v = J * t.volume[i] + t.grad_box[i].dot(e) - t.volume[i] * e.sum() + t.grad_self[i].dot(u[i]);
  for (int k = t.face_start[i]; k < t.face_start[i + 1]; ++k) {
    const CellFace& f = t.faces[k];
    const Eigen::Vector3d& w = u[f.other];
    v += f.grad_other[0] * (f.flip & 1 ? -w[0] : w[0]) + f.grad_other[1] * (f.flip & 2 ? -w[1] : w[1]) +
         f.grad_other[2] * (f.flip & 4 ? -w[2] : w[2]);
  }
  return v;
}

// Upper bound on a particle's local solid fraction after the packing moved since its cells were
// computed: box volume ratio J, every particle at most u off the affine map of the box. To
// first order a cell cannot have shrunk below V J - S (4 u + R_max |1/l - l|), l = J^(1/3):
// each face moves by at most 3 u under the sites' motion and tilts by about u more, and fixed
// radii make the radical planes deviate from the affine map by at most R_max |1/l - l|.
// Returns 1 when the bound says nothing (the cell could have vanished).
inline double rho_upper_bound(double rho_then, double volume, double surface, double J, double u,
                              double r_max) {
  const double l = std::cbrt(J);
  const double v_min = volume * J - surface * (4 * u + r_max * std::abs(1 / l - l));
  return v_min > 0 ? std::min(1.0, rho_then * volume / v_min) : 1.0;
}


struct CellOptions {
  Backend backend = Backend::voro;
  // OpenMP threads for the cells (CGAL builds its triangulation on one); the result is the
  // same for any count.
  int threads = 1;
  // Off: volumes and their total only (voro++ then skips the faces; CGAL computes them anyway).
  bool derivatives = true;
  // CGAL: the first image layer to try (e.g. a slightly widened needed_margin of the previous
  // tessellation of a slowly changing packing); results depend on it only to rounding.
  double margin_hint = 0.0;
};

// Throws SimulationError when a cell is empty (a hidden sphere) or the cells cannot be closed.
// The backends agree to rounding (1e-12 of a volume, tests/dem/test_voronoi.cpp). voro++
// decides a vertex's side of a plane within a tolerance, which a nearly degenerate packing (a
// lattice perturbed by 1e-11 of its spacing) can defeat: a cell then misses a cut and the cells
// overlap. Its cells must tile the box to 1e-9; when they do not, CGAL (exact predicates)
// computes them instead, and the result says so (`backend`).
VoronoiResult power_cells(const std::vector<Eigen::Vector3d>& centres,
                          const std::vector<double>& radii, const VoronoiBox& box,
                          const CellOptions& options = {});

VoronoiResult power_cells_cgal(const std::vector<Eigen::Vector3d>& centres,
                               const std::vector<double>& radii, const VoronoiBox& box,
                               double margin_hint, int threads);
VoronoiResult power_cells_voro(const std::vector<Eigen::Vector3d>& centres,
                               const std::vector<double>& radii, const VoronoiBox& box, int threads,
                               bool derivatives);

}  // namespace densa::voronoi
