#pragma once
// The periodic cell shared by dem/ and unitcell/ (after YADE's Cell): an orthorhombic box of
// edge lengths L, deformed by an imposed diagonal velocity gradient. Positions are wrapped into
// [0, L); the branch vector between two particles is taken to the nearest image.
#include <Eigen/Core>
#include <cmath>

namespace densa {

struct PeriodicCell {
  Eigen::Vector3d size{1.0, 1.0, 1.0};      // edge lengths L [m]
  Eigen::Vector3d strain_rate{0.0, 0.0, 0.0};  // diagonal velocity gradient dL/dt / L [1/s]

  double volume() const { return size.prod(); }

  // Affine deformation for a time dt at the imposed rate (exact exponential of a diagonal rate).
  void deform(double dt) {
    for (int i = 0; i < 3; ++i) size[i] *= std::exp(strain_rate[i] * dt);
  }

  // Nearest-image shift of a difference vector d (component-wise).
  Eigen::Vector3d shortest(Eigen::Vector3d d) const {
    for (int i = 0; i < 3; ++i) d[i] -= size[i] * std::nearbyint(d[i] / size[i]);
    return d;
  }

  // Wrap a position into [0, L).
  Eigen::Vector3d wrap(Eigen::Vector3d x) const {
    for (int i = 0; i < 3; ++i) {
      x[i] -= size[i] * std::floor(x[i] / size[i]);
      if (x[i] >= size[i]) x[i] = 0.0;  // -tiny + L rounds to L
    }
    return x;
  }
};

}  // namespace densa
