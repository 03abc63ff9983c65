#pragma once
// The finite-element mesh of one eighth of a sphere (centre at the origin, x, y, z >= 0), by
// Gmsh (OpenCASCADE sphere intersected with a box), second-order tetrahedra in CalculiX's
// C3D10 node order, with the curved surface as element faces and the symmetry-plane nodes.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace densa::fe {

struct OctantMesh {
  double radius = 0.0;
  double mesh_size = 0.0;
  std::vector<Eigen::Vector3d> nodes;                 // node i has id i + 1
  std::vector<std::array<int, 10>> tets;             // C3D10 order, 0-based node indices
  std::vector<std::pair<int, int>> sphere_faces;     // (tet index, C3D10 face 1..4)
  std::array<std::vector<int>, 3> symmetry_nodes;    // nodes on x = 0, y = 0, z = 0
  double volume() const;                              // of the straight-sided tets
};

// Meshes the octant with target element size `mesh_size`; throws SimulationError (naming
// Gmsh) when meshing fails.
OctantMesh mesh_octant(double radius, double mesh_size);

}  // namespace densa::fe
