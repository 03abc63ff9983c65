#include "dem/voronoi/voronoi.hpp"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "dem/common/error.hpp"
#include "dem/common/parallel.hpp"

namespace densa::voronoi {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb0 = CGAL::Regular_triangulation_vertex_base_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K, Vb0>;
// Hidden points are not kept: a hidden real sphere is an error anyway, and keeping them costs.
using Cb0 = CGAL::Regular_triangulation_cell_base_3<K, CGAL::Triangulation_cell_base_3<K>,
                                                    CGAL::Discard_hidden_points>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<int, K, Cb0>;  // index into the duals
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Rt = CGAL::Regular_triangulation_3<K, Tds>;
using Wp = K::Weighted_point_3;
using P3 = K::Point_3;

Eigen::Vector3d to_eigen(const P3& p) { return {p.x(), p.y(), p.z()}; }

// The dual of a cell: its weighted circumcentre, a vertex of the power diagram. In floating
// point it is meaningless for a nearly flat tetrahedron (a perturbed lattice has many), so
// those are constructed exactly: inexact_dual returns false for them.
bool inexact_dual(const Rt& rt, Rt::Cell_handle c, Eigen::Vector3d& q) {
  const Eigen::Vector3d a = to_eigen(c->vertex(0)->point().point()),
                        b = to_eigen(c->vertex(1)->point().point()),
                        d = to_eigen(c->vertex(2)->point().point()),
                        e = to_eigen(c->vertex(3)->point().point());
  const double len = std::max({(b - a).norm(), (d - a).norm(), (e - a).norm(), (d - b).norm(),
                               (e - b).norm(), (e - d).norm()});
  if (!(std::abs((b - a).dot((d - a).cross(e - a))) > 1e-6 * len * len * len)) return false;
  q = to_eigen(rt.dual(c));
  return true;
}

Eigen::Vector3d exact_dual(Rt::Cell_handle c) {
  using KE = CGAL::Exact_predicates_exact_constructions_kernel;
  auto exact = [&](int k) {
    const auto& p = c->vertex(k)->point();
    return KE::Weighted_point_3(KE::Point_3(p.x(), p.y(), p.z()), p.weight());
  };
  const auto q = KE().construct_weighted_circumcenter_3_object()(exact(0), exact(1), exact(2), exact(3));
  return {CGAL::to_double(q.x()), CGAL::to_double(q.y()), CGAL::to_double(q.z())};
}

// The finite edges at vertex v, each once (as cell, index of v, index of the other end), from
// a walk over its incident cells. Read-only, so threads may walk at once: CGAL's own walk
// marks the cells, and its thread-safe variant keeps a hash set, slower than these short
// linear searches (a site has about 25 cells and 15 edges).
void incident_edges(const Rt& rt, Rt::Vertex_handle v, std::vector<Rt::Cell_handle>& cells,
                    std::vector<Rt::Edge>& edges) {
  cells.clear();
  edges.clear();
  cells.push_back(v->cell());
  for (std::size_t head = 0; head < cells.size(); ++head) {
    const Rt::Cell_handle c = cells[head];
    const int iv = c->index(v);
    for (int k = 0; k < 4; ++k) {
      if (k == iv) continue;
      const Rt::Cell_handle next = c->neighbor(k);
      if (std::find(cells.begin(), cells.end(), next) == cells.end()) cells.push_back(next);
      const Rt::Vertex_handle w = c->vertex(k);
      if (rt.is_infinite(w)) continue;
      bool seen = false;
      for (const auto& e : edges) seen = seen || e.first->vertex(e.third) == w;
      if (!seen) edges.emplace_back(c, iv, k);
    }
  }
}

// Images of one particle whose distance outside the box (largest over the axes) is in
// [m_lo, m_hi): shifted copies along periodic axes, mirrors across walls. A wall is the
// radical plane of a sphere and its mirror, so a particle's own mirrors bound its cell by the
// walls; inside the box a mirror is never nearer (in power) than its original, so mirrors of
// other particles never cut a cell there, and mirrors across two walls (corner images, which
// only add degenerate cospherical sets) are left out: at most one reflection per image.
// The particle itself counts when m_lo = 0.
// `out` receives each image with its flip bits (bit a: mirrored across a wall of axis a).
void images_in_shell(const Eigen::Vector3d& x, const VoronoiBox& box, double m_lo, double m_hi,
                     std::vector<std::pair<Eigen::Vector3d, std::uint8_t>>& out, bool with_self) {
  std::array<std::vector<std::pair<double, double>>, 3> axis;  // (coordinate, outside)
  for (int a = 0; a < 3; ++a) {
    const double lo = box.lo[a], hi = box.hi[a], L = hi - lo;
    auto& v = axis[a];
    v.emplace_back(x[a], 0.0);
    if (box.periodic[a]) {
      const int layers = static_cast<int>(std::ceil(m_hi / L)) + 1;
      for (int k = -layers; k <= layers; ++k) {
        const double y = x[a] + k * L;
        const double o = std::max({lo - y, y - hi, 0.0});
        if (k != 0 && o < m_hi) v.emplace_back(y, o);
      }
    } else {
      if (x[a] - lo < m_hi) v.emplace_back(2 * lo - x[a], x[a] - lo);
      if (hi - x[a] < m_hi) v.emplace_back(2 * hi - x[a], hi - x[a]);
    }
  }
  for (std::size_t i = 0; i < axis[0].size(); ++i)
    for (std::size_t j = 0; j < axis[1].size(); ++j)
      for (std::size_t k = 0; k < axis[2].size(); ++k) {
        const Eigen::Vector3d y(axis[0][i].first, axis[1][j].first, axis[2][k].first);
        if (i == 0 && j == 0 && k == 0) {
          if (with_self) out.emplace_back(y, 0);
          continue;
        }
        const int flip = (!box.periodic[0] && i > 0) | (!box.periodic[1] && j > 0) << 1 |
                         (!box.periodic[2] && k > 0) << 2;
        if (flip != 0 && (flip & (flip - 1)) != 0) continue;  // more than one reflection
        const double o = std::max({axis[0][i].second, axis[1][j].second, axis[2][k].second});
        if (o >= m_lo && o < m_hi) out.emplace_back(y, static_cast<std::uint8_t>(flip));
      }
}

// The power cells of the real particles in a triangulation holding them and some images.
// `needed` is the margin that certifies the result: an image left out lies at least `margin`
// outside the box along some axis, so it cannot cut a real cell when, at each vertex q of that
// cell (power distance pw to its site), (distance from q to the widened box)^2 - R_max^2 >= pw.
// `closed` is false when a real cell is unbounded (a hull edge has an infinite cell).
// Vertex id v: particle v for v < n; image v - n of particle image_of[v - n] (flip bits
// image_flip[v - n]).
VoronoiResult cells_of(const Rt& rt, std::size_t n, const VoronoiBox& box, double rmax2,
                       const std::vector<int>& image_of, const std::vector<std::uint8_t>& image_flip,
                       int threads, bool& closed, double& needed) {
  VoronoiResult res;
  res.volume.assign(n, 0.0);
  res.surface.assign(n, 0.0);
  res.grad_self.assign(n, Eigen::Vector3d::Zero());
  res.grad_box.assign(n, Eigen::Vector3d::Zero());
  res.images = static_cast<int>(rt.number_of_vertices() - n);
  closed = true;
  needed = 0.0;
  // The dual (weighted circumcentre: a power-cell vertex) of each finite cell with a real
  // vertex, once; cells of images only are not needed. Computed over threads, except the
  // exact constructions for flat cells (CGAL's lazy exact numbers are not shared across
  // threads here).
  std::vector<Rt::Cell_handle> with_real;
  with_real.reserve(rt.number_of_finite_cells() / 2);
  for (auto it = rt.finite_cells_begin(); it != rt.finite_cells_end(); ++it) {
    it->info() = -1;
    for (int k = 0; k < 4; ++k)
      if (it->vertex(k)->info() < static_cast<int>(n)) {
        it->info() = static_cast<int>(with_real.size());
        with_real.push_back(it);
        break;
      }
  }
  std::vector<Eigen::Vector3d> dual(with_real.size());
  std::vector<char> flat(with_real.size(), 0);
  for_chunks(threads, with_real.size(), [&](int, std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) flat[k] = !inexact_dual(rt, with_real[k], dual[k]);
  });
  for (std::size_t k = 0; k < with_real.size(); ++k)
    if (flat[k]) dual[k] = exact_dual(with_real[k]);
  // Each edge with a real particle at one end is a power-cell face: its polygon (the duals of
  // the cells around the edge) gives a pyramid to each real end. A real particle on the hull
  // has a hull edge, whose cells include an infinite one: its cell is not closed. Faces of
  // zero area (an edge of a degenerate, e.g. lattice, configuration) are left out of the
  // certificate: their polygons may hold the meaningless dual of a flat tetrahedron.
  // Faces are gathered from each real site's incident edges (CGAL's all-edges iterator
  // circles every edge, images' included, to pick the cell that reports it: most of the
  // cost), sites taken in the triangulation's memory order (spatially sorted on insertion,
  // so the walks stay in cache) and split over threads; an edge between two real sites is
  // visited from both, each side its own face. The result must not depend on where CGAL's
  // handles sit in memory nor on the thread count: each polygon starts at its lowest cell
  // index and turns from owner to neighbour, and each particle sums its faces in the order
  // of the neighbours' ids.
  const double tiny_area = 1e-9 * rmax2;
  const int real = static_cast<int>(n);
  struct Face {
    int other;  // vertex id (its order is deterministic)
    double volume, area;
    Eigen::Vector3d grad_self, grad_other, grad_box;
  };
  auto particle_of = [&](int v) { return v < real ? v : image_of[v - real]; };
  auto flip_of = [&](int v) { return v < real ? std::uint8_t{0} : image_flip[v - real]; };
  std::vector<Rt::Vertex_handle> sites;
  sites.reserve(n);
  for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v)
    if (v->info() < real) sites.push_back(v);
  const int chunks = chunk_count(threads, sites.size());
  // Per chunk: the particles' faces as CellFace records, and where each particle's run of
  // them starts.
  std::vector<std::vector<CellFace>> part(chunks);
  std::vector<std::vector<std::pair<int, std::size_t>>> runs(chunks);
  std::vector<double> part_needed(chunks, 0.0);
  std::vector<char> part_open(chunks, 0);
  for_chunks(threads, sites.size(), [&](int t, std::size_t first, std::size_t last) {
    double need = 0.0;
    // Certificate at a vertex q of the cell of site p (weight w).
    auto certify = [&](const Eigen::Vector3d& q, const Eigen::Vector3d& p, double w) {
      const double pw = (q - p).squaredNorm() - w;
      const double inside = std::min((q - box.lo).minCoeff(), (box.hi - q).minCoeff());
      need = std::max(need, std::sqrt(std::max(0.0, pw + rmax2)) - inside);
    };
    std::vector<int> poly;
    std::vector<Rt::Cell_handle> cells;
    std::vector<Rt::Edge> edges;
    std::vector<Face> own;
    for (std::size_t k_site = first; k_site < last; ++k_site) {
      const auto a = sites[k_site];
      const int ia = a->info();
      incident_edges(rt, a, cells, edges);
      const Eigen::Vector3d pa = to_eigen(a->point().point());
      own.clear();
      for (const auto& e : edges) {
        const bool a_first = e.first->vertex(e.second) == a;
        const auto b = a_first ? e.first->vertex(e.third) : e.first->vertex(e.second);
        poly.clear();
        auto cc = rt.incident_cells(e), done = cc;
        do {
          if (rt.is_infinite(cc)) {
            part_open[t] = 1;
            return;
          }
          poly.push_back(cc->info());
        } while (++cc != done);
        if (!a_first) std::reverse(poly.begin(), poly.end());  // turn the same way round a -> b
        std::rotate(poly.begin(), std::min_element(poly.begin(), poly.end()), poly.end());
        const Eigen::Vector3d pb = to_eigen(b->point().point());
        const Eigen::Vector3d nrm = (pb - pa).normalized();
        // Area and centroid from the fan of triangles at the polygon's first vertex.
        double signed_area = 0.0;
        Eigen::Vector3d moment = Eigen::Vector3d::Zero();
        const Eigen::Vector3d& q0 = dual[poly[0]];
        for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
          const Eigen::Vector3d &q1 = dual[poly[k]], &q2 = dual[poly[k + 1]];
          const double tri = 0.5 * (q1 - q0).cross(q2 - q0).dot(nrm);
          signed_area += tri;
          moment += tri * (q0 + q1 + q2) / 3.0;
        }
        const double face = std::abs(signed_area);
        const bool real_face = face > tiny_area;
        // Derivatives of the owner's volume (voronoi.hpp); a face of zero area contributes none.
        const Eigen::Vector3d centroid = real_face ? Eigen::Vector3d(moment / signed_area) : q0;
        const double w = real_face ? face / (pb - pa).norm() : 0.0;
        const Eigen::Vector3d ga = w * (centroid - pa), gb = w * (centroid - pb);
        // Signed height: a site may lie outside its own power cell.
        own.push_back({b->info(), (q0 - pa).dot(nrm) * face / 3.0, face, ga, -gb,
                       ga.cwiseProduct(pa - box.lo) - gb.cwiseProduct(pb - box.lo)});
        if (real_face)
          for (int k : poly) certify(dual[k], pa, a->point().weight());
      }
      // Only this thread writes particle ia's sums.
      std::sort(own.begin(), own.end(), [](const Face& x, const Face& y) { return x.other < y.other; });
      runs[t].emplace_back(ia, part[t].size());
      for (const Face& f : own) {
        res.volume[ia] += f.volume;
        res.surface[ia] += f.area;
        res.grad_self[ia] += f.grad_self;
        res.grad_box[ia] += f.grad_box;
        part[t].push_back({particle_of(f.other), flip_of(f.other), f.grad_other});
      }
    }
    part_needed[t] = need;
  });
  for (int t = 0; t < chunks; ++t) {
    if (part_open[t]) {
      closed = false;
      return res;
    }
    needed = std::max(needed, part_needed[t]);
  }
  // The faces in particle order (CSR); a hidden particle has none.
  std::vector<int> count(n, 0);
  for (int t = 0; t < chunks; ++t)
    for (std::size_t r = 0; r < runs[t].size(); ++r) {
      const std::size_t end = r + 1 < runs[t].size() ? runs[t][r + 1].second : part[t].size();
      count[runs[t][r].first] = static_cast<int>(end - runs[t][r].second);
    }
  res.face_start.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) res.face_start[i + 1] = res.face_start[i] + count[i];
  res.faces.resize(res.face_start[n]);
  for (int t = 0; t < chunks; ++t)
    for (std::size_t r = 0; r < runs[t].size(); ++r) {
      const std::size_t begin = runs[t][r].second;
      const std::size_t end = r + 1 < runs[t].size() ? runs[t][r + 1].second : part[t].size();
      std::copy(part[t].begin() + begin, part[t].begin() + end,
                res.faces.begin() + res.face_start[runs[t][r].first]);
    }
  for (std::size_t i = 0; i < n; ++i) {
    if (!(res.volume[i] > 0.0))
      throw EmptyCellError(fmt::format("voronoi: particle {} has an empty power cell (its sphere "
                                       "is hidden by its neighbours)",
                                       i),
                           i);
    res.total += res.volume[i];
  }
  return res;
}

}  // namespace

VoronoiResult power_cells(const std::vector<Eigen::Vector3d>& c, const std::vector<double>& r,
                          const VoronoiBox& box, const CellOptions& o) {
  if (c.empty()) throw InputError("voronoi: no particle");
  if (c.size() != r.size()) throw InputError("voronoi: centres and radii differ in number");
  if (o.backend == Backend::voro) {
    try {
      return power_cells_voro(c, r, box, o.threads, o.derivatives);
    } catch (const NotTiledError&) {
      // voro++ lost a cut to its tolerance (voronoi.hpp): the exact construction instead.
    } catch (const EmptyCellError&) {
      // An empty cell from voro++ is either a hidden sphere or a cell its tolerance cut away
      // in a nearly degenerate arrangement: the exact construction decides (and throws the
      // same error for a hidden sphere).
    }
  }
  VoronoiResult res = power_cells_cgal(c, r, box, o.margin_hint, o.threads);
  res.backend = Backend::cgal;
  return res;
}

VoronoiResult power_cells_cgal(const std::vector<Eigen::Vector3d>& c, const std::vector<double>& r,
                               const VoronoiBox& box, double margin_hint, int threads) {
  const Eigen::Vector3d size = box.hi - box.lo;
  const double box_volume = size.prod();
  const double rmax = *std::max_element(r.begin(), r.end());
  // Images are added in shells until the certificate of cells_of holds: a first margin that
  // is often enough, then the margin the certificate asks for (at most doubling per pass, as
  // the cells of a too-thin shell are too large and overstate it), inserted into the same
  // triangulation.
  double margin = margin_hint > 0
                      ? margin_hint
                      : std::max(2.5 * rmax, 2.4 * std::cbrt(box_volume / static_cast<double>(c.size())));
  Rt rt;
  std::vector<std::pair<Eigen::Vector3d, std::uint8_t>> shell;
  std::vector<std::pair<Wp, int>> pts;
  std::vector<int> image_of;  // particle of each image (vertex id - n)
  std::vector<std::uint8_t> image_flip;
  double inserted = 0.0;
  int next_image = static_cast<int>(c.size());  // vertex ids: particles 0..n-1, then images
  for (int pass = 0; pass < 12; ++pass) {
    pts.clear();
    for (std::size_t i = 0; i < c.size(); ++i) {
      shell.clear();
      images_in_shell(c[i], box, inserted, margin, shell, pass == 0);
      const Wp::Weight w = r[i] * r[i];
      for (std::size_t k = 0; k < shell.size(); ++k) {
        const Eigen::Vector3d& y = shell[k].first;
        const bool self = pass == 0 && k == 0;
        pts.emplace_back(Wp(P3(y.x(), y.y(), y.z()), w), self ? static_cast<int>(i) : next_image++);
        if (!self) {
          image_of.push_back(static_cast<int>(i));
          image_flip.push_back(shell[k].second);
        }
      }
    }
    rt.insert(pts.begin(), pts.end());
    inserted = margin;
    bool closed = false;
    double needed = 0.0;
    auto res = cells_of(rt, c.size(), box, rmax * rmax, image_of, image_flip, threads, closed, needed);
    if (!closed) {
      margin *= 2;
      continue;
    }
    if (needed >= margin) {
      margin = std::min(1.02 * needed, 2 * margin);
      continue;
    }
    if (std::abs(res.total / box_volume - 1.0) < 1e-9) {
      res.needed_margin = needed;
      return res;
    }
    margin *= 2;  // certified but not summing (rounding in a degenerate case): widen anyway
  }
  throw SimulationError("voronoi: the power cells do not tile the box (a particle outside the "
                        "box, or too few particles to close the cells)");
}

}  // namespace densa::voronoi
