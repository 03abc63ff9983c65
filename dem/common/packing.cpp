#include "dem/common/packing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dem/common/close_pairs.hpp"
#include "dem/common/error.hpp"

namespace densa::inline common {

double Packing::solid_volume() const {
  double v = 0.0;
  for (double r : radii) v += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  return v;
}

double Packing::density() const {
  return solid_volume() / (hi - lo).prod();
}

void Packing::validate(double tol) const {
  if (centres.empty()) throw InputError("packing is empty: no particle");
  if (centres.size() != radii.size())
    throw InputError("packing: centres and radii differ in number");
  const Eigen::Vector3d size = hi - lo;
  if (!(size.minCoeff() > 0) || !size.allFinite())
    throw InputError(
        fmt::format("packing: box edges ({}, {}, {}) must be > 0", size.x(), size.y(), size.z()));
  const double cut = std::min(tol, 1.0);  // a wall cuts a sphere at most to its centre
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const double r = radii[i];
    if (!(std::isfinite(r) && r > 0))
      throw InputError(
          fmt::format("packing: particle {} has radius {}: allowed range (0, inf)", i, r));
    if (!centres[i].allFinite())
      throw InputError(fmt::format("packing: particle {} has a non-finite centre", i));
    for (int a = 0; a < 3; ++a) {
      const double lo_ok = periodic[a] ? lo[a] : lo[a] + r * (1 - cut);
      const double hi_ok = periodic[a] ? hi[a] : hi[a] - r * (1 - cut);
      if (centres[i][a] < lo_ok - 1e-12 * size[a] || centres[i][a] > hi_ok + 1e-12 * size[a])
        throw InputError(fmt::format(
            "packing: particle {} (centre {:.6g} {:.6g} {:.6g}, radius "
            "{:.6g}) is not inside the box [{:.6g}, {:.6g}] along axis {}",
            i, centres[i].x(), centres[i].y(), centres[i].z(), r, lo[a], hi[a], "xyz"[a]));
    }
  }
  if (tol == kAnyOverlap) return;
  for_close_pairs(
      centres, radii, lo, hi, periodic, [&](int i, int j, const Eigen::Vector3d&, double d) {
        const double overlap = radii[i] + radii[j] - d;
        if (overlap > tol * std::min(radii[i], radii[j]))
          throw InputError(
              fmt::format("packing: particles {} and {} overlap by {:.3g} of the smaller "
                          "radius (allowed: {})",
                          i, j, overlap / std::min(radii[i], radii[j]), tol));
      });
}

}  // namespace densa::inline common
