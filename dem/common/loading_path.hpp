#pragma once
// The loading path, one type for the DEM, the unit cell, the FE cell and the fit: a diagonal
// log-strain direction d (the cell edges follow L_i ~ exp(d_i t); negative compresses).
// Isostatic d = (-1, -1, -1); closed die along z d = (0, 0, -1); custom: any d.
#include <Eigen/Core>
#include <array>

#include "dem/common/names.hpp"

namespace densa::inline common {

enum class PathKind { isostatic, die, custom };

inline constexpr std::array<Named<PathKind>, 3> kPathNames{
    {{"isostatic", PathKind::isostatic}, {"die", PathKind::die}, {"custom", PathKind::custom}}};

// The paths the DEM and the FE cell run (no custom direction there).
inline constexpr std::array<Named<PathKind>, 2> kAxialPathNames{
    {{"isostatic", PathKind::isostatic}, {"die", PathKind::die}}};

// The direction of a named path (`custom` for PathKind::custom).
inline Eigen::Vector3d path_direction(PathKind kind, const Eigen::Vector3d& custom = {-1, -1, -1}) {
  switch (kind) {
    case PathKind::isostatic:
      return {-1.0, -1.0, -1.0};
    case PathKind::die:
      return {0.0, 0.0, -1.0};
    case PathKind::custom:
      break;
  }
  return custom;
}

// Axes the path moves.
inline std::array<bool, 3> loaded_axes(PathKind kind) {
  const Eigen::Vector3d d = path_direction(kind);
  return {d[0] != 0.0, d[1] != 0.0, d[2] != 0.0};
}

inline std::string_view path_name(PathKind kind) { return name_of(kPathNames, kind); }

}  // namespace densa::inline common
