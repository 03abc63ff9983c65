// The voro++ backend of power_cells: the one file that includes voro++ (Rycroft, Chaos 19,
// 041111, 2009; the library LAMMPS's compute voronoi/atom uses). Each cell is cut from a box
// around its particle by the radical planes of its neighbours, nearest first, until no
// farther particle can cut it; walls are the container's faces and periodic axes its images.
// The derivatives of voronoi.hpp come from the faces: their areas, vertices and the site
// across each (a neighbour's id and, on a periodic axis, which of its images: found from the
// face normal, to which the line of centres is parallel).
#include <voro++/voro++.hh>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <memory>

#include "dem/common/error.hpp"
#include "dem/common/parallel.hpp"
#include "dem/voronoi/voronoi.hpp"

namespace densa::voronoi {
namespace {

// voro++'s tolerances are absolute (1e-11): the packing is given to it in units of its mean
// spacing, so that they are relative ones.
struct Frame {
  Eigen::Vector3d lo;
  double unit;
};

std::unique_ptr<voro::container_poly> make_container(const std::vector<Eigen::Vector3d>& c,
                                                     const std::vector<double>& r,
                                                     const VoronoiBox& box, const Frame& f) {
  const Eigen::Vector3d size = (box.hi - box.lo) / f.unit;
  // About 3.5 particles a block: the cells of 4000 and of 1e5 polydisperse spheres 5 % faster
  // than at voro++'s own guess of 5.6 (its pre_container's; `densa voronoi` 3.5 % faster as a
  // process, pinned alternated runs; 3 and 4 about the same). A block size changes the order
  // in which a cell meets its neighbours' planes, so the cells at the level of rounding.
  const double block = std::cbrt(3.5);
  int nb[3];
  for (int a = 0; a < 3; ++a) nb[a] = std::max(1, static_cast<int>(std::lround(size[a] / block)));
  auto con = std::make_unique<voro::container_poly>(0.0, size[0], 0.0, size[1], 0.0, size[2], nb[0],
                                                    nb[1], nb[2], box.periodic[0], box.periodic[1],
                                                    box.periodic[2], 8);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d x = (c[i] - f.lo) / f.unit;
    con->put(static_cast<int>(i), x[0], x[1], x[2], r[i] / f.unit);
  }
  return con;
}

// What one cell's faces give (voronoi.hpp), in metres: the derivatives of its volume and one
// CellFace per face, in an order that does not depend on voro++'s.
class FaceWork {
 public:
  FaceWork(const std::vector<Eigen::Vector3d>& c, const std::vector<double>& r, const VoronoiBox& box,
           const Frame& f, double tiny_area)
      : c_(c), r_(r), box_(box), f_(f), size_(box.hi - box.lo), tiny_area_(tiny_area) {}

  // Appends cell i's faces to `faces`, sets its derivatives in `res`.
  void add(voro::voronoicell_neighbor& cell, int i, VoronoiResult& res, std::vector<CellFace>& faces) {
    // One pass over each face's vertices gives its area, normal and centroid (voro++'s own
    // face_areas, normals and surface_area would walk the cell three more times).
    cell.neighbors(neigh_);
    cell.face_vertices(fv_);
    cell.vertices(vert_);  // relative to the particle, in container units
    const Eigen::Vector3d& xi = c_[i];
    Eigen::Vector3d grad_self = Eigen::Vector3d::Zero(), grad_box = Eigen::Vector3d::Zero();
    double surface = 0.0;
    const std::size_t first = faces.size();
    std::size_t at = 0;  // into fv: a count, then that many vertex indices, per face
    for (std::size_t s = 0; s < neigh_.size(); ++s) {
      const int count = fv_[at];
      const std::size_t v0 = at + 1;
      at += count + 1;
      // The fan at the first vertex; voro++ lists a face's vertices clockwise seen from
      // outside, so the summed cross products point inwards.
      Eigen::Vector3d area_vec = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
      double fan = 0.0;
      const Eigen::Vector3d q0 = vertex(fv_[v0]);
      for (int k = 1; k + 1 < count; ++k) {
        const Eigen::Vector3d q1 = vertex(fv_[v0 + k]), q2 = vertex(fv_[v0 + k + 1]);
        const Eigen::Vector3d cr = 0.5 * (q2 - q0).cross(q1 - q0);  // outwards
        const double tri = cr.norm();
        area_vec += cr;
        fan += tri;
        moment += tri * (q0 + q1 + q2) / 3.0;
      }
      const double a_face = area_vec.norm();
      surface += a_face;
      // The site across the face: a wall's mirror of this particle, or a neighbour's image
      // (its image matters only to the derivatives, which a face of no area has not).
      int other = i;
      std::uint8_t flip = 0;
      const int j = neigh_[s];
      const bool real_face = a_face > tiny_area_;
      Eigen::Vector3d d = Eigen::Vector3d::Zero();  // site across minus this site [m]
      if (j < 0) {  // voro++'s walls: -1, -2 the low and high x, then y, then z
        const int axis = (-j - 1) / 2;
        const double wall = (-j - 1) % 2 == 0 ? box_.lo[axis] : box_.hi[axis];
        d[axis] = 2 * (wall - xi[axis]);
        flip = static_cast<std::uint8_t>(1 << axis);
      } else {
        other = j;
        if (real_face) {
          const Eigen::Vector3d nrm = area_vec / a_face;
          d = across(i, j, nrm, q0.dot(nrm));
        }
      }
      Eigen::Vector3d grad_other = Eigen::Vector3d::Zero();
      if (real_face) {
        const Eigen::Vector3d centroid = moment / fan;  // relative to this particle
        const double w = a_face / d.norm();
        const Eigen::Vector3d ga = w * centroid, gb = w * (centroid - d);  // (c - x), (c - y)
        grad_self += ga;
        grad_other = -gb;
        grad_box += ga.cwiseProduct(xi - box_.lo) - gb.cwiseProduct(xi + d - box_.lo);
      }
      faces.push_back({other, flip, grad_other});
    }
    // One order for any voro++ face order: by the site across.
    std::stable_sort(faces.begin() + first, faces.end(), [](const CellFace& x, const CellFace& y) {
      return x.other != y.other ? x.other < y.other : x.flip < y.flip;
    });
    res.surface[i] = surface;
    res.grad_self[i] = grad_self;
    res.grad_box[i] = grad_box;
  }

 private:
  Eigen::Vector3d vertex(int v) const {
    return Eigen::Vector3d(vert_[3 * v], vert_[3 * v + 1], vert_[3 * v + 2]) * f_.unit;
  }

  // Neighbour j's image across the face of normal nrm, h from particle i. In a small box the
  // nearest image need not be that one: it is the one whose radical plane is the face's plane
  // (the line of centres parallel to the normal, the plane (|d|^2 + R_i^2 - R_j^2) / (2 |d|)
  // from particle i). A particle may face its own image: d = 0 is then no candidate.
  Eigen::Vector3d across(int i, int j, const Eigen::Vector3d& nrm, double h) const {
    Eigen::Vector3d d = c_[j] - c_[i];
    for (int a = 0; a < 3; ++a)
      if (box_.periodic[a]) d[a] -= size_[a] * std::round(d[a] / size_[a]);
    const double dr2 = r_[i] * r_[i] - r_[j] * r_[j];
    auto misfit = [&](const Eigen::Vector3d& v) {
      const double len = v.norm();
      if (!(len > 0)) return 2.0;
      return (1.0 - v.dot(nrm) / len) + std::abs((len * len + dr2) / (2 * len) - h) / f_.unit;
    };
    if (misfit(d) < 1e-6) return d;
    Eigen::Vector3d best = d;
    double best_fit = misfit(d);
    for (int sx = -2; sx <= 2; ++sx)
      for (int sy = -2; sy <= 2; ++sy)
        for (int sz = -2; sz <= 2; ++sz) {
          const int shift[3] = {sx, sy, sz};
          Eigen::Vector3d v = d;
          bool allowed = true;
          for (int a = 0; a < 3; ++a) {
            allowed = allowed && (shift[a] == 0 || box_.periodic[a]);
            v[a] += shift[a] * size_[a];
          }
          if (allowed && misfit(v) < best_fit) {
            best_fit = misfit(v);
            best = v;
          }
        }
    return best;
  }

  const std::vector<Eigen::Vector3d>& c_;
  const std::vector<double>& r_;
  const VoronoiBox& box_;
  Frame f_;
  Eigen::Vector3d size_;
  double tiny_area_;
  std::vector<int> neigh_, fv_;
  std::vector<double> vert_;
};

}  // namespace

VoronoiResult power_cells_voro(const std::vector<Eigen::Vector3d>& c, const std::vector<double>& r,
                               const VoronoiBox& box, int threads, bool derivatives) {
  const std::size_t n = c.size();
  const Eigen::Vector3d size = box.hi - box.lo;
  const double box_volume = size.prod();
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      if (!box.periodic[a] && !(c[i][a] >= box.lo[a] && c[i][a] <= box.hi[a]))
        throw SimulationError(fmt::format(
            "voronoi: particle {} lies outside the walls of axis {} ({} not in [{}, {}])", i, a,
            c[i][a], box.lo[a], box.hi[a]));
  const Frame f{box.lo, std::cbrt(box_volume / static_cast<double>(n))};
  const double rmax = *std::max_element(r.begin(), r.end());
  const double tiny_area = 1e-9 * rmax * rmax;  // as the CGAL path: no derivative from such a face

  // The particles in the container's order (block by block), split into chunks; each chunk
  // has a container of its own (voro++ keeps per-cell state in it), so that threads never share
  // one. A cell depends only on the particles, never on the chunk: the result is the same for
  // any thread count.
  auto con0 = make_container(c, r, box, f);
  std::vector<std::pair<int, int>> order;  // (block, index in block)
  order.reserve(n);
  for (int ijk = 0; ijk < con0->nxyz; ++ijk)
    for (int q = 0; q < con0->co[ijk]; ++q) order.emplace_back(ijk, q);
  if (order.size() != n)
    throw SimulationError("voronoi: a particle could not be placed in the cells' container");

  VoronoiResult res;
  res.volume.assign(n, 0.0);
  if (derivatives) {
    res.surface.assign(n, 0.0);
    res.grad_self.assign(n, Eigen::Vector3d::Zero());
    res.grad_box.assign(n, Eigen::Vector3d::Zero());
  }
  std::vector<char> empty(n, 0);
  // Per chunk: the faces of its particles, and where each particle's run of them starts.
  const int chunks = chunk_count(threads, n);
  std::vector<std::vector<CellFace>> part(chunks);
  std::vector<std::vector<std::pair<int, std::size_t>>> runs(chunks);
  for_chunks(threads, n, [&](int t, std::size_t first, std::size_t last) {
    std::unique_ptr<voro::container_poly> own;
    voro::container_poly* con = con0.get();
    if (t > 0) {
      own = make_container(c, r, box, f);
      con = own.get();
    }
    auto cells = [&](auto& cell, auto&& per_cell) {
      for (std::size_t k = first; k < last; ++k) {
        const auto [ijk, q] = order[k];
        const int i = con->id[ijk][q];
        if (!con->compute_cell(cell, ijk, q)) {
          empty[i] = 1;
          continue;
        }
        res.volume[i] = cell.volume() * f.unit * f.unit * f.unit;
        per_cell(cell, i);
      }
    };
    if (derivatives) {
      // voronoicell_neighbor tracks the neighbour of each face, at some cost.
      voro::voronoicell_neighbor cell;
      FaceWork work(c, r, box, f, tiny_area);
      part[t].reserve(16 * (last - first));
      cells(cell, [&](voro::voronoicell_neighbor& cl, int i) {
        runs[t].emplace_back(i, part[t].size());
        work.add(cl, i, res, part[t]);
      });
    } else {
      voro::voronoicell cell;
      cells(cell, [](voro::voronoicell&, int) {});
    }
  });
  for (std::size_t i = 0; i < n; ++i)
    if (empty[i] || !(res.volume[i] > 0.0))
      throw EmptyCellError(fmt::format("voronoi: particle {} has an empty power cell (its sphere "
                                       "is hidden by its neighbours)",
                                       i),
                           i);
  for (std::size_t i = 0; i < n; ++i) res.total += res.volume[i];
  if (!(std::abs(res.total / box_volume - 1.0) < 1e-9))
    throw NotTiledError(fmt::format("voronoi: the power cells sum to {} of the box, not 1 (too "
                                      "few particles to close the cells?)",
                                      res.total / box_volume));
  if (!derivatives) return res;
  // The faces in particle order (CSR).
  std::vector<std::size_t> begin(n), count(n, 0);
  for (int t = 0; t < chunks; ++t)
    for (std::size_t k = 0; k < runs[t].size(); ++k) {
      const std::size_t end = k + 1 < runs[t].size() ? runs[t][k + 1].second : part[t].size();
      begin[runs[t][k].first] = runs[t][k].second;
      count[runs[t][k].first] = end - runs[t][k].second;
    }
  res.face_start.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) res.face_start[i + 1] = res.face_start[i] + static_cast<int>(count[i]);
  res.faces.resize(res.face_start[n]);
  std::vector<int> chunk_of(n, 0);
  for (int t = 0; t < chunks; ++t)
    for (const auto& run : runs[t]) chunk_of[run.first] = t;
  for (std::size_t i = 0; i < n; ++i)
    std::copy_n(part[chunk_of[i]].begin() + begin[i], count[i], res.faces.begin() + res.face_start[i]);
  return res;
}

}  // namespace densa::voronoi
