#include "unitcell/strain_path.hpp"

#include <cmath>
#include <fmt/format.h>

#include "dem/common/error.hpp"

namespace densa::unitcell {

void StrainPath::validate() const {
  if (segments.empty()) throw InputError("strain path '" + name + "' has no segment");
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const auto& s = segments[i];
    if (!s.direction.allFinite() || s.direction.norm() == 0.0)
      throw InputError(fmt::format("strain path '{}', segment {}: direction must be finite and "
                                   "non-zero",
                                   name, i + 1));
    if (!(std::isfinite(s.length) && s.length > 0.0))
      throw InputError(fmt::format("strain path '{}', segment {}: length = {} must be in (0, inf)",
                                   name, i + 1, s.length));
    if (s.points < 1 || s.points > 1000000)
      throw InputError(fmt::format("strain path '{}', segment {}: points = {} must be in "
                                   "[1, 1000000]",
                                   name, i + 1, s.points));
  }
}

double length_to_density(const Eigen::Vector3d& d, double rho_start, double rho_end) {
  // rho(t) = rho_start exp(-(d_x + d_y + d_z) t)
  const double volumetric = -d.sum();
  if (!(volumetric > 0.0))
    throw InputError(fmt::format("strain direction ({}, {}, {}) does not compress the cell "
                                 "(its components must sum to < 0)",
                                 d.x(), d.y(), d.z()));
  return std::log(rho_end / rho_start) / volumetric;
}

StrainPath path_through_densities(const std::string& name, const Eigen::Vector3d& d,
                                  double rho_start, const std::vector<double>& densities) {
  StrainPath p{name, {}};
  double prev = rho_start;
  for (double rho : densities) {
    p.segments.push_back({d, length_to_density(d, prev, rho), 1});
    prev = rho;
  }
  return p;
}

StrainPath monotone_path(PathKind kind, double rho_start, double rho_max, int points,
                         const Eigen::Vector3d& custom_direction) {
  if (!(std::isfinite(rho_max) && rho_max > rho_start && rho_max < 1.0))
    throw InputError(fmt::format("rho-max = {} is outside the allowed range ({:.6f}, 1): the "
                                 "lattice starts touching at rho = {:.6f}",
                                 rho_max, rho_start, rho_start));
  const Eigen::Vector3d d = path_direction(kind, custom_direction);
  const std::string name = kind == PathKind::custom
                               ? fmt::format("custom({},{},{})", d.x(), d.y(), d.z())
                               : std::string(path_name(kind));
  StrainPath p{name, {{d, length_to_density(d, rho_start, rho_max), points}}};
  p.validate();
  return p;
}

}  // namespace densa::unitcell
