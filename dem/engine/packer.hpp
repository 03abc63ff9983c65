#pragma once
// The random loose packer.
#include <Eigen/Core>
#include <array>

#include "dem/common/packing.hpp"

namespace densa::engine {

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

// Random loose packing: random centres, radii grown from a fraction to full size in 120 stages
// while pairwise overlaps are relaxed away (Gauss-Seidel sweeps over a neighbour list with a
// skin of R/4, each sweep over only the particles the last one moved, so its cost follows the
// overlaps left: linear in N, 1e6 spheres in about 100 s); loose at intermediate sizes, to 1e-7
// R at full size; no overlap left above 1e-6 R (checked over all pairs at the end).
// Throws SimulationError when the target cannot be reached without overlaps.
Packing random_packing(const PackOptions& opt);

}  // namespace densa::engine
