#pragma once
// A packing: sphere centres and radii in a box, periodic or walled along each axis.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace densa::dem {

struct Packing {
  std::vector<Eigen::Vector3d> centres;  // [m]
  std::vector<double> radii;             // [m]
  Eigen::Vector3d lo{0, 0, 0}, hi{1e-3, 1e-3, 1e-3};
  std::array<bool, 3> periodic{false, false, false};
  unsigned seed = 0;       // the seed that generated it (0: not generated here)
  std::string source;      // where it came from

  double solid_volume() const;
  double density() const;  // sum of sphere volumes / box volume
  // Throws InputError naming the particle (or pair) and the allowed range: empty packing,
  // non-finite or non-positive radius, centre outside the box (walls: sphere outside by more
  // than `overlap_tol` R), pair overlap above overlap_tol * min(R).
  void validate(double overlap_tol = 1e-3) const;
};

struct PackOptions {
  int count = 32;
  double radius = 0.15e-3;          // mean radius [m]
  double polydispersity = 0.0;      // radii uniform in [r (1 - p), r (1 + p)], p in [0, 0.9)
  double density = 0.0;             // target solid fraction; 0: use `box` as given
  Eigen::Vector3d box{1e-3, 1e-3, 1e-3};  // edge lengths [m] (ignored when density > 0: cube)
  std::array<bool, 3> periodic{false, false, false};
  unsigned seed = 1;
  double progress_seconds = 0.0;  // > 0: a progress line on stderr at most this often
  void validate() const;
};

// Random loose packing: random centres, radii grown from a fraction to full size while
// pairwise overlaps are relaxed away (Gauss-Seidel sweeps over a cell grid, O(N) each; loose
// at intermediate sizes, to 1e-7 R at full size); no overlap left above 1e-6 R.
// Throws SimulationError when the target cannot be reached without overlaps.
Packing random_packing(const PackOptions& opt);

}  // namespace densa::dem
