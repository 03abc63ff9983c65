#pragma once
// The finite-element mesh of one eighth of a sphere (centre at the origin, x, y, z >= 0),
// second-order tetrahedra in CalculiX's C3D10 node order, with the curved surface as element
// faces and the symmetry-plane nodes.
//
// Gmsh makes it (mesh_octant, in densa_fe_gmsh), but only the small densa-mesh program links
// Gmsh and its OpenCASCADE/X11/OpenGL stack: densa runs that program (mesh_octant_program) and
// reads the mesh back from a text file, so commands that do not mesh load none of it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace densa::unitcell::fe {

struct OctantMesh {
  double radius = 0.0;
  double mesh_size = 0.0;
  // Contact-refined meshes (contact_size > 0): the element size is contact_size within the
  // distance `zone` of the three contact points (R,0,0), (0,R,0), (0,0,R) and grows linearly to
  // mesh_size over the further distance `grading`. contact_size 0: uniform mesh_size.
  double contact_size = 0.0;
  double zone = 0.0;
  double grading = 0.0;
  std::vector<Eigen::Vector3d> nodes;                 // node i has id i + 1
  std::vector<std::array<int, 10>> tets;             // C3D10 order, 0-based node indices
  std::vector<std::pair<int, int>> sphere_faces;     // (tet index, C3D10 face 1..4)
  std::array<std::vector<int>, 3> symmetry_nodes;    // nodes on x = 0, y = 0, z = 0
  double volume() const;                              // of the straight-sided tets
};

// Meshes the octant with Gmsh at target element size `mesh_size`, graded down to
// `contact_size` within `zone` of the contact points, over the further distance `grading`, when contact_size > 0 (Gmsh
// Distance + Threshold fields); throws SimulationError (naming Gmsh) when meshing fails.
// Defined in densa_fe_gmsh (linked by densa-mesh only).
OctantMesh mesh_octant(double radius, double mesh_size, double contact_size = 0.0,
                       double zone = 0.0, double grading = 0.0);

// The mesh file densa-mesh writes and densa reads: a "densa octant mesh 1" line, then counted
// sections (nodes, tets, faces, sym x|y|z); a graded mesh's second line also carries
// "contact <c> zone <z> grading <d>" (a uniform mesh's file is as before). Numbers are written shortest-exact, so a mesh read
// back is bit-identical to the one Gmsh made.
std::string format_mesh_text(const OctantMesh& mesh);
// Throws InputError naming `name`, the line and what is wrong (counts, indices out of range).
OctantMesh parse_mesh_text(const std::string& text, const std::string& name);
void write_mesh_file(const std::string& path, const OctantMesh& mesh);  // atomic (.part, rename)
OctantMesh read_mesh_file(const std::string& path);

// densa-mesh next to the running executable (/proc/self/exe).
std::string default_mesher_path();
// Runs `mesher` (argv, no shell) to mesh into `out` and reads the result back. Throws
// InputError when the program is missing, SimulationError (with its message) when it fails.
// contact_size > 0 asks for the graded mesh (mesh_octant).
OctantMesh mesh_octant_program(const std::string& mesher, double radius, double mesh_size,
                               const std::string& out, double contact_size = 0.0,
                               double zone = 0.0, double grading = 0.0);

}  // namespace densa::unitcell::fe
