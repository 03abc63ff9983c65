#pragma once
// VTK snapshots of particles (legacy ASCII polydata: points with radius and local solid
// fraction), opened in ParaView with a Glyph filter scaled by "radius".
#include <Eigen/Core>
#include <string>
#include <vector>

namespace densa::io {

void write_vtk_particles(const std::string& path, const std::vector<Eigen::Vector3d>& x,
                         const std::vector<double>& radius, const std::vector<double>& rho_local,
                         const std::string& title);

}  // namespace densa::io
