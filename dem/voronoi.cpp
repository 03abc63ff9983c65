#include "dem/voronoi.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "dem/error.hpp"

namespace densa::dem {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb0 = CGAL::Regular_triangulation_vertex_base_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K, Vb0>;
using Cb = CGAL::Regular_triangulation_cell_base_3<K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Rt = CGAL::Regular_triangulation_3<K, Tds>;
using Wp = K::Weighted_point_3;
using P3 = K::Point_3;

Eigen::Vector3d to_eigen(const P3& p) { return {p.x(), p.y(), p.z()}; }

// Images of one axis: the identity plus shifts (periodic) or mirrors (walls) within `margin`.
std::vector<double> axis_images(double x, double lo, double hi, bool periodic, double margin) {
  std::vector<double> out{x};
  const double L = hi - lo;
  if (periodic) {
    const int layers = static_cast<int>(std::ceil(margin / L)) + 1;
    for (int k = -layers; k <= layers; ++k)
      if (k != 0 && x + k * L > lo - margin && x + k * L < hi + margin) out.push_back(x + k * L);
  } else {
    if (x - lo < margin) out.push_back(2 * lo - x);
    if (hi - x < margin) out.push_back(2 * hi - x);
  }
  return out;
}

VoronoiResult compute(const std::vector<Eigen::Vector3d>& c, const std::vector<double>& r,
                      const VoronoiBox& box, double margin, bool& closed) {
  std::vector<std::pair<Wp, int>> pts;
  pts.reserve(c.size() * 2);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto xs = axis_images(c[i].x(), box.lo.x(), box.hi.x(), box.periodic[0], margin);
    const auto ys = axis_images(c[i].y(), box.lo.y(), box.hi.y(), box.periodic[1], margin);
    const auto zs = axis_images(c[i].z(), box.lo.z(), box.hi.z(), box.periodic[2], margin);
    for (std::size_t a = 0; a < xs.size(); ++a)
      for (std::size_t b = 0; b < ys.size(); ++b)
        for (std::size_t d = 0; d < zs.size(); ++d)
          pts.emplace_back(Wp(P3(xs[a], ys[b], zs[d]), r[i] * r[i]),
                           a == 0 && b == 0 && d == 0 ? static_cast<int>(i) : -1);
  }
  Rt rt;
  rt.insert(pts.begin(), pts.end());
  VoronoiResult res;
  res.images = static_cast<int>(pts.size() - c.size());
  res.volume.assign(c.size(), -1.0);
  closed = true;
  std::vector<Rt::Edge> edges;
  for (auto it = rt.finite_vertices_begin(); it != rt.finite_vertices_end(); ++it) {
    const Rt::Vertex_handle v = it;
    const int i = v->info();
    if (i < 0) continue;
    const Eigen::Vector3d p = to_eigen(v->point().point());
    edges.clear();
    rt.incident_edges(v, std::back_inserter(edges));
    double vol = 0.0;
    for (const auto& e : edges) {
      const auto a = e.first->vertex(e.second), b = e.first->vertex(e.third);
      const auto w = a == v ? b : a;
      if (rt.is_infinite(w)) {
        closed = false;
        return res;
      }
      const Eigen::Vector3d n = (to_eigen(w->point().point()) - p).normalized();
      std::vector<Eigen::Vector3d> poly;
      auto cc = rt.incident_cells(e), done = cc;
      do {
        if (rt.is_infinite(cc)) {
          closed = false;
          return res;
        }
        poly.push_back(to_eigen(rt.dual(cc)));
      } while (++cc != done);
      Eigen::Vector3d area = Eigen::Vector3d::Zero();
      for (std::size_t k = 1; k + 1 < poly.size(); ++k)
        area += (poly[k] - poly[0]).cross(poly[k + 1] - poly[0]);
      vol += (poly[0] - p).dot(n) * std::abs(0.5 * area.dot(n)) / 3.0;
    }
    res.volume[i] = vol;
  }
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!(res.volume[i] > 0.0))
      throw SimulationError(fmt::format("voronoi: particle {} has an empty power cell (its sphere "
                                        "is hidden by its neighbours)",
                                        i));
    res.total += res.volume[i];
  }
  return res;
}

}  // namespace

VoronoiResult power_cells(const std::vector<Eigen::Vector3d>& c, const std::vector<double>& r,
                          const VoronoiBox& box) {
  if (c.empty()) throw InputError("voronoi: no particle");
  const Eigen::Vector3d size = box.hi - box.lo;
  const double box_volume = size.prod();
  const double rmax = *std::max_element(r.begin(), r.end());
  double margin = std::max(4.0 * rmax, 2.0 * std::cbrt(box_volume / c.size()));
  for (int attempt = 0; attempt < 6; ++attempt, margin *= 2) {
    bool closed = false;
    auto res = compute(c, r, box, margin, closed);
    if (closed && std::abs(res.total / box_volume - 1.0) < 1e-9) return res;
  }
  throw SimulationError("voronoi: the power cells do not tile the box (a particle outside the "
                        "box, or too few particles to close the cells)");
}

}  // namespace densa::dem
