#pragma once
// The periodic cell shared by dem/ and unitcell/ (after YADE's Cell): an orthorhombic box from
// lo with edge lengths L, deformed by an imposed diagonal velocity gradient. Positions wrap
// into [lo, lo + L); a difference vector is taken to the nearest image.
#include <Eigen/Core>
#include <cmath>

namespace densa::inline common {

struct PeriodicCell {
  Eigen::Vector3d lo{0.0, 0.0, 0.0};           // origin [m]
  Eigen::Vector3d size{1.0, 1.0, 1.0};         // edge lengths L [m]
  Eigen::Vector3d strain_rate{0.0, 0.0, 0.0};  // diagonal velocity gradient dL/dt / L [1/s]

  double volume() const { return size.prod(); }

  // Edge lengths after a time t at the imposed rate (exact exponential of a diagonal rate).
  Eigen::Vector3d size_after(double t) const {
    return {size[0] * std::exp(strain_rate[0] * t), size[1] * std::exp(strain_rate[1] * t),
            size[2] * std::exp(strain_rate[2] * t)};
  }

  // Whole periods to add to coordinate x of axis a to bring it into [lo, lo + L).
  int image_shift(double x, int a) const {
    return -static_cast<int>(std::floor((x - lo[a]) / size[a]));
  }

  // Coordinate x of axis a wrapped into [lo, lo + L) (fmod: exact, whatever the distance).
  double wrap(double x, int a) const {
    return lo[a] + std::fmod(std::fmod(x - lo[a], size[a]) + size[a], size[a]);
  }

  // Nearest-image shift of a difference vector d (component-wise).
  Eigen::Vector3d shortest(Eigen::Vector3d d) const {
    for (int i = 0; i < 3; ++i) d[i] -= size[i] * std::nearbyint(d[i] / size[i]);
    return d;
  }
};

}  // namespace densa::inline common
