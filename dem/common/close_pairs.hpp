#pragma once
// Sphere pairs closer than their radii sum, periodic images included: the O(N) grid search that
// Packing::validate and the packer share.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace densa::inline common {

// Pairs closer than their radii sum (with periodic images), by a uniform grid of cells at least
// 2 r_max wide stored as one sorted array (counting sort), so a sweep over 1e5-1e6 spheres
// costs O(N) with no allocation per particle. The cells are visited in order and each cell's
// neighbour cells listed once (a periodic grid of fewer than three cells wraps onto itself):
// neighbours in memory are neighbours in space. f(i, j, d = x_j - x_i, |d|) sees each pair
// once, with i < j; it must not move the particles.
template <class F>
void for_close_pairs(const std::vector<Eigen::Vector3d>& x, const std::vector<double>& r,
                     const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                     const std::array<bool, 3>& periodic, F&& f) {
  const double rmax = *std::max_element(r.begin(), r.end());
  const Eigen::Vector3d size = hi - lo;
  std::array<int, 3> n;
  for (int a = 0; a < 3; ++a)
    n[a] = std::clamp(static_cast<int>(size[a] / (2 * rmax)), 1, 1 << 10);
  const int cells = n[0] * n[1] * n[2];
  auto cell_of = [&](const Eigen::Vector3d& p) {
    int c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>((p[a] - lo[a]) / size[a] * n[a]), 0, n[a] - 1);
    return (c[0] * n[1] + c[1]) * n[2] + c[2];
  };
  const int np = static_cast<int>(x.size());
  std::vector<int> cell(np), start(cells + 1, 0), order(np);
  for (int p = 0; p < np; ++p) ++start[(cell[p] = cell_of(x[p])) + 1];
  for (int c = 0; c < cells; ++c) start[c + 1] += start[c];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int p = 0; p < np; ++p) order[fill[cell[p]]++] = p;
  }
  // The centres and radii in the grid's order: the sweep reads them in runs, not scattered.
  std::vector<Eigen::Vector3d> xs(np);
  std::vector<double> rs(np);
  for (int k = 0; k < np; ++k) xs[k] = x[order[k]], rs[k] = r[order[k]];
  std::vector<int> near;
  near.reserve(27);
  for (int c = 0; c < cells; ++c) {
    if (start[c] == start[c + 1]) continue;
    const int ci[3] = {c / (n[1] * n[2]), (c / n[2]) % n[1], c % n[2]};
    near.clear();
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        for (int dk = -1; dk <= 1; ++dk) {
          int q[3] = {ci[0] + di, ci[1] + dj, ci[2] + dk};
          bool skip = false;
          for (int a = 0; a < 3; ++a) {
            if (q[a] < 0 || q[a] >= n[a]) {
              if (!periodic[a]) skip = true;
              q[a] = (q[a] + n[a]) % n[a];
            }
          }
          if (!skip) near.push_back((q[0] * n[1] + q[1]) * n[2] + q[2]);
        }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    for (int k = start[c]; k < start[c + 1]; ++k) {
      const int p = order[k];
      const Eigen::Vector3d xp = xs[k];
      const double rp = rs[k];
      for (int q : near)
        for (int l = start[q]; l < start[q + 1]; ++l) {
          const int o = order[l];
          Eigen::Vector3d d = xs[l] - xp;
          // The nearest image, as d - L nearbyint(d / L); within half a box that is d itself
          // (nearbyint rounds 0.5 to 0), so the division is only for the rare pair across.
          for (int a = 0; a < 3; ++a)
            if (periodic[a] && std::abs(d[a]) > 0.5 * size[a]) d[a] -= size[a] * std::nearbyint(d[a] / size[a]);
          // Most candidates are far apart: a squared test with a margin far above rounding
          // rejects them without the root; the rest take the exact test as before. One branch
          // for both tests: o > p alone would be a coin toss for the predictor.
          const double reach = rp + rs[l];
          if ((o <= p) | (d.squaredNorm() > reach * reach * (1 + 1e-9))) continue;
          const double dist = d.norm();
          if (dist < reach) f(p, o, d, dist);
        }
    }
  }
}

}  // namespace densa::inline common
