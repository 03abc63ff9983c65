#pragma once
// Loading paths of the unit cell: piecewise-constant diagonal log-strain directions. In a
// segment the cell edges follow L_i(t) = L_i(0) exp(d_i t), t in [0, length]; a negative d_i
// compresses axis i. Isostatic d = (-1, -1, -1); closed die along z d = (0, 0, -1).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dem/common/loading_path.hpp"

namespace densa::unitcell {


struct PathSegment {
  Eigen::Vector3d direction{-1.0, -1.0, -1.0};  // d: log-strain rates per unit t
  double length = 0.0;                          // t range of the segment, > 0
  int points = 200;                             // output points in the segment, >= 1
};

struct StrainPath {
  std::string name;  // "isostatic", "die", "custom(...)"
  std::vector<PathSegment> segments;

  void validate() const;  // throws InputError naming the segment and field
};

inline std::optional<PathKind> path_from_name(std::string_view name) {
  return from_name(kPathNames, name);
}
inline std::string path_names() { return names_of(kPathNames); }  // "isostatic, die, custom"

// Log-strain length that takes the density from rho_start to rho_end along direction d.
double length_to_density(const Eigen::Vector3d& d, double rho_start, double rho_end);

// A path along direction d from rho_start through the given increasing densities, one output
// point at each (how the fit and the DEM comparisons evaluate the unit cell at given rho).
StrainPath path_through_densities(const std::string& name, const Eigen::Vector3d& d,
                                  double rho_start, const std::vector<double>& densities);

// A single monotone segment from rho_start to rho_max (rho_max in (rho_start, 1)).
StrainPath monotone_path(PathKind kind, double rho_start, double rho_max, int points,
                         const Eigen::Vector3d& custom_direction = {-1.0, -1.0, -1.0});

}  // namespace densa::unitcell
