// The Gmsh half of the octant mesh (see octant_mesh.hpp): only densa-mesh links this file.
#include "unitcell/fe/octant_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <gmsh.h>
#include <map>

#include "dem/common/error.hpp"

namespace densa::unitcell::fe {
namespace {

// C3D10 (Abaqus/CalculiX) mid-side nodes 4..9 sit on corner edges (0,1) (1,2) (2,0) (0,3)
// (1,3) (2,3); faces 1..4 have corners (0,1,2) (0,3,1) (1,3,2) (2,3,0).
constexpr int kEdges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
constexpr int kFaces[4][3] = {{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {2, 3, 0}};

double signed_volume(const std::vector<Eigen::Vector3d>& x, const std::array<int, 10>& t) {
  return (x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]).dot(x[t[3]] - x[t[0]]) / 6.0;
}

struct GmshSession {
  GmshSession() {
    gmsh::initialize(0, nullptr, false);  // never parse our argv (Gmsh exits on unknown ones)
    gmsh::option::setNumber("General.Terminal", 0);
  }
  ~GmshSession() { gmsh::finalize(); }
};

}  // namespace

OctantMesh mesh_octant(double radius, double mesh_size, double contact_size, double zone,
                       double grading) {
  const bool graded = contact_size > 0;
  if (graded && !(contact_size < mesh_size && zone >= 0 && grading > 0))
    throw InputError(fmt::format("the contact size {} must be below the size {}, the zone {} >= 0 "
                                 "and the grading distance {} > 0",
                                 contact_size, mesh_size, zone, grading));
  OctantMesh m;
  m.radius = radius;
  m.mesh_size = mesh_size;
  if (graded) {
    m.contact_size = contact_size;
    m.zone = zone;
    m.grading = grading;
  }
  GmshSession session;
  try {
    gmsh::model::add("octant");
    const int sphere = gmsh::model::occ::addSphere(0, 0, 0, radius);
    const int box = gmsh::model::occ::addBox(0, 0, 0, 2 * radius, 2 * radius, 2 * radius);
    std::vector<std::pair<int, int>> out;
    std::vector<std::vector<std::pair<int, int>>> map;
    gmsh::model::occ::intersect({{3, sphere}}, {{3, box}}, out, map);
    gmsh::model::occ::synchronize();
    gmsh::option::setNumber("Mesh.MeshSizeMax", mesh_size);
    gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * (graded ? contact_size : mesh_size));
    if (graded) {
      // The octant's vertices where the sphere meets the cell faces: (R,0,0), (0,R,0), (0,0,R).
      std::vector<std::pair<int, int>> points;
      gmsh::model::getEntities(points, 0);
      std::vector<double> contacts;
      for (const auto& [dim, tag] : points) {
        double x0, y0, z0, x1, y1, z1;
        gmsh::model::getBoundingBox(dim, tag, x0, y0, z0, x1, y1, z1);
        const double r = std::sqrt(x0 * x0 + y0 * y0 + z0 * z0);
        const int on_axes = (std::abs(x0) < 1e-9 * radius) + (std::abs(y0) < 1e-9 * radius) +
                            (std::abs(z0) < 1e-9 * radius);
        if (std::abs(r - radius) < 1e-9 * radius && on_axes == 2) contacts.push_back(tag);
      }
      if (contacts.size() != 3)
        throw SimulationError(fmt::format("Gmsh octant has {} contact-point vertices, not 3",
                                          contacts.size()));
      // Size = contact_size within `zone` of the points, growing linearly to mesh_size over the
      // further distance `grading`.
      const int dist = gmsh::model::mesh::field::add("Distance");
      gmsh::model::mesh::field::setNumbers(dist, "PointsList", contacts);
      const int thr = gmsh::model::mesh::field::add("Threshold");
      gmsh::model::mesh::field::setNumber(thr, "InField", dist);
      gmsh::model::mesh::field::setNumber(thr, "SizeMin", contact_size);
      gmsh::model::mesh::field::setNumber(thr, "SizeMax", mesh_size);
      gmsh::model::mesh::field::setNumber(thr, "DistMin", zone);
      gmsh::model::mesh::field::setNumber(thr, "DistMax", zone + grading);
      gmsh::model::mesh::field::setAsBackgroundMesh(thr);
    }
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    gmsh::option::setNumber("Mesh.ElementOrder", 2);
    gmsh::option::setNumber("Mesh.Optimize", 1);
    gmsh::option::setNumber("Mesh.HighOrderOptimize", 1);
    gmsh::model::mesh::generate(3);

    std::vector<std::size_t> tags;
    std::vector<double> xyz, param;
    gmsh::model::mesh::getNodes(tags, xyz, param, -1, -1, true, false);
    std::map<std::size_t, int> index;
    for (std::size_t i = 0; i < tags.size(); ++i) {
      index[tags[i]] = static_cast<int>(i);
      m.nodes.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    }
    std::vector<std::size_t> etags, enodes;
    gmsh::model::mesh::getElementsByType(11, etags, enodes);  // 10-node tetrahedra
    if (etags.empty()) throw SimulationError("Gmsh produced no 10-node tetrahedra");
    std::map<std::array<int, 3>, std::pair<int, int>> face_of;  // sorted corners -> (tet, face)
    for (std::size_t e = 0; e < etags.size(); ++e) {
      std::array<int, 10> g;
      for (int k = 0; k < 10; ++k) g[k] = index.at(enodes[10 * e + k]);
      std::array<int, 10> t;
      std::copy(g.begin(), g.begin() + 4, t.begin());
      if (signed_volume(m.nodes, t) < 0) std::swap(t[1], t[2]);
      // Mid-side nodes by geometry: the one nearest to each corner edge's midpoint.
      for (int k = 0; k < 6; ++k) {
        const Eigen::Vector3d mid = 0.5 * (m.nodes[t[kEdges[k][0]]] + m.nodes[t[kEdges[k][1]]]);
        int best = g[4];
        for (int q = 4; q < 10; ++q)
          if ((m.nodes[g[q]] - mid).norm() < (m.nodes[best] - mid).norm()) best = g[q];
        t[4 + k] = best;
      }
      const int ti = static_cast<int>(m.tets.size());
      m.tets.push_back(t);
      for (int f = 0; f < 4; ++f) {
        std::array<int, 3> c{t[kFaces[f][0]], t[kFaces[f][1]], t[kFaces[f][2]]};
        std::sort(c.begin(), c.end());
        face_of[c] = {ti, f + 1};
      }
    }
    // Curved surface: the 2D entities whose nodes all lie on the sphere.
    std::vector<std::pair<int, int>> surfaces;
    gmsh::model::getEntities(surfaces, 2);
    for (const auto& [dim, tag] : surfaces) {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> el, nd;
      gmsh::model::mesh::getElements(types, el, nd, dim, tag);
      bool spherical = true;
      std::vector<std::array<int, 3>> tris;
      for (std::size_t k = 0; k < types.size(); ++k) {
        if (types[k] != 9) continue;  // 6-node triangles
        for (std::size_t e = 0; e < el[k].size(); ++e) {
          std::array<int, 3> c{index.at(nd[k][6 * e]), index.at(nd[k][6 * e + 1]),
                               index.at(nd[k][6 * e + 2])};
          for (int q : c)
            if (std::abs(m.nodes[q].norm() - radius) > 1e-6 * radius) spherical = false;
          std::sort(c.begin(), c.end());
          tris.push_back(c);
        }
      }
      if (!spherical) continue;
      for (const auto& c : tris) {
        const auto it = face_of.find(c);
        if (it == face_of.end()) throw SimulationError("Gmsh surface triangle without a tetrahedron");
        m.sphere_faces.push_back(it->second);
      }
    }
  } catch (const SimulationError&) {
    throw;
  } catch (const std::exception& e) {
    throw SimulationError(fmt::format("Gmsh failed to mesh the octant (R = {}, size = {}{}): {}",
                                      radius, mesh_size,
                                      graded ? fmt::format(", contact size = {}, zone = {}, grading = {}",
                                                           contact_size, zone, grading)
                                             : "",
                                      e.what()));
  }
  if (m.sphere_faces.empty()) throw SimulationError("Gmsh mesh has no spherical surface");
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    for (int a = 0; a < 3; ++a)
      if (std::abs(m.nodes[i][a]) < 1e-9 * radius) m.symmetry_nodes[a].push_back(static_cast<int>(i));
  return m;
}

}  // namespace densa::unitcell::fe
