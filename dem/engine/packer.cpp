#include "dem/engine/packer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>

#include "dem/common/close_pairs.hpp"
#include "dem/common/error.hpp"

namespace densa::engine {

void PackOptions::validate() const {
  if (count < 1 || count > 10000000)
    throw InputError(fmt::format("pack: count = {} must be in [1, 1e7]", count));
  if (!(radius > 0 && std::isfinite(radius)))
    throw InputError(fmt::format("pack: radius = {} must be in (0, inf)", radius));
  if (!(polydispersity >= 0 && polydispersity < 0.9))
    throw InputError(fmt::format("pack: polydispersity = {} must be in [0, 0.9)", polydispersity));
  if (!(density >= 0 && density < 0.6))
    throw InputError(
        fmt::format("pack: density = {} must be in (0, 0.6) (loose packings; 0 to "
                    "give the box)",
                    density));
  if (!(box.minCoeff() > 0)) throw InputError("pack: box edges must be > 0");
  if (density == 0) {
    // The spheres' volume against the box's (E[r^3] = R^3 (1 + p^2) for r uniform in
    // R (1 +- p)): a box they cannot fill loosely is refused before the packer tries.
    const double solid = count * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius *
                         (1 + polydispersity * polydispersity);
    const double fill = solid / box.prod();
    if (!(fill < 0.6))
      throw InputError(fmt::format(
          "pack: {} spheres of radius {:.4g} mm fill {:.3g} of the {:.4g} x {:.4g} x {:.4g} mm box "
          "(allowed: below 0.6, loose packings): fewer spheres, a smaller radius or a larger --box-mm",
          count, radius * 1e3, fill, box[0] * 1e3, box[1] * 1e3, box[2] * 1e3));
  }
}

namespace {
// The pairs that can touch before the next rebuild: closer than r_i + r_j + skin when built,
// valid while no particle has moved plus grown by half the skin since.
class NearPairs {
 public:
  NearPairs(const Eigen::Vector3d& box, const std::array<bool, 3>& periodic, double skin)
      : box_(box), inv_box_(box.cwiseInverse()), periodic_(periodic), skin_(skin) {}

  void build(const std::vector<Eigen::Vector3d>& x, const std::vector<double>& r) {
    const int n = static_cast<int>(x.size());
    std::vector<double> reach(r);
    for (double& v : reach) v += 0.5 * skin_;
    std::vector<std::pair<int, int>> pairs;
    for_close_pairs(x, reach, Eigen::Vector3d::Zero(), box_, periodic_,
                    [&](int i, int j, const Eigen::Vector3d&, double) { pairs.emplace_back(i, j); });
    start_.assign(n + 1, 0);
    for (const auto& [i, j] : pairs) ++start_[i + 1], ++start_[j + 1];
    for (int i = 0; i < n; ++i) start_[i + 1] += start_[i];
    other_.resize(2 * pairs.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (const auto& [i, j] : pairs) other_[fill[i]++] = j, other_[fill[j]++] = i;
    x0_ = x;
    r0_ = r;
    ++builds_;
  }
  bool valid_for(int i, const Eigen::Vector3d& x, double r) const {
    return shift(x - x0_[i]).norm() + (r - r0_[i]) < 0.5 * skin_;
  }
  // The minimum-image separation.
  Eigen::Vector3d shift(Eigen::Vector3d d) const {
    for (int a = 0; a < 3; ++a)
      if (periodic_[a]) d[a] -= box_[a] * std::nearbyint(d[a] * inv_box_[a]);
    return d;
  }
  template <class F>
  void for_near(int i, F&& f) const {
    for (int k = start_[i]; k < start_[i + 1]; ++k) f(other_[k]);
  }
  long builds() const { return builds_; }

 private:
  Eigen::Vector3d box_, inv_box_;
  std::array<bool, 3> periodic_;
  double skin_;
  std::vector<int> start_, other_;
  std::vector<Eigen::Vector3d> x0_;
  std::vector<double> r0_;
  long builds_ = 0;
};

// Positions in the order of a grid of cells 2 R_max wide: neighbours in space are then
// neighbours in memory. Returns order[k] = the input index at place k.
std::vector<int> spatial_order(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& box, double rmax) {
  std::array<int, 3> n;
  for (int a = 0; a < 3; ++a) n[a] = std::clamp(static_cast<int>(box[a] / (2 * rmax)), 1, 1 << 10);
  std::vector<long> key(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    long c = 0;
    for (int a = 0; a < 3; ++a)
      c = c * n[a] + std::clamp(static_cast<int>(x[i][a] / box[a] * n[a]), 0, n[a] - 1);
    key[i] = c;
  }
  std::vector<int> order(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  return order;
}

std::optional<Packing> try_packing(const PackOptions& o, unsigned attempt) {
  std::mt19937_64 rng(o.seed + 1000003ULL * attempt);
  Packing p;
  p.periodic = o.periodic;
  p.seed = o.seed;
  p.source = fmt::format("densa pack: {} spheres, radius {} m, polydispersity {}, seed {}", o.count,
                         o.radius, o.polydispersity, o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < o.count; ++i)
    p.radii.push_back(o.radius * (1.0 + o.polydispersity * (2 * u(rng) - 1)));
  Eigen::Vector3d box = o.box;
  if (o.density > 0) {
    double vs = 0;
    for (double r : p.radii) vs += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    box.setConstant(std::cbrt(vs / o.density));
  }
  p.lo.setZero();
  p.hi = box;
  auto clamp_inside = [&](Eigen::Vector3d& x, double r) {
    for (int a = 0; a < 3; ++a) {
      if (p.periodic[a]) {
        x[a] -= box[a] * std::floor(x[a] / box[a]);
      } else {
        x[a] = std::clamp(x[a], r, box[a] - r);
      }
    }
  };
  std::vector<Eigen::Vector3d> drawn(o.count);
  for (int i = 0; i < o.count; ++i) {
    drawn[i] = Eigen::Vector3d(u(rng) * box.x(), u(rng) * box.y(), u(rng) * box.z());
    clamp_inside(drawn[i], p.radii[i]);
  }
  // Work on the particles in space order; the packing keeps the order they were drawn in.
  const double rmax = *std::max_element(p.radii.begin(), p.radii.end());
  const std::vector<int> order = spatial_order(drawn, box, rmax);
  const int n = o.count;
  std::vector<Eigen::Vector3d> x(n);
  std::vector<double> full(n), r(n);
  for (int k = 0; k < n; ++k) {
    x[k] = drawn[order[k]];
    full[k] = p.radii[order[k]];
  }
  NearPairs near(box, p.periodic, 0.25 * o.radius);
  // Removes the overlap of pair (i, j) at once (Gauss-Seidel); a particle held by a wall leaves
  // the whole correction to its partner. Returns the overlap / smaller radius before (0: none).
  auto resolve = [&](int i, int j, double floor, double gap) {
    const Eigen::Vector3d d = near.shift(x[j] - x[i]);
    const double reach = r[i] + r[j] - floor * std::min(r[i], r[j]);
    if (d.squaredNorm() >= reach * reach) return 0.0;  // most pairs: no root
    const double dist = d.norm();
    const double ov = r[i] + r[j] - dist;
    const Eigen::Vector3d nrm = dist > 0 ? Eigen::Vector3d(d / dist) : Eigen::Vector3d(1, 0, 0);
    const Eigen::Vector3d xi = x[i], xj = x[j];
    const double push = 1.02 * ov + gap * std::min(r[i], r[j]);
    x[i] -= 0.5 * push * nrm;
    x[j] += 0.5 * push * nrm;
    clamp_inside(x[i], r[i]);
    clamp_inside(x[j], r[j]);
    // What a wall held back, the partner takes.
    const double moved = near.shift(x[j] - xj).dot(nrm) - near.shift(x[i] - xi).dot(nrm);
    const double rest = push - moved;
    if (rest > 1e-3 * push) {
      x[i] -= 0.5 * rest * nrm;
      x[j] += 0.5 * rest * nrm;
      clamp_inside(x[i], r[i]);
      clamp_inside(x[j], r[j]);
    }
    return ov / std::min(r[i], r[j]);
  };
  // Grow the radii in stages; after each, sweep until the overlaps are small. A sweep visits
  // only the particles moved in the previous one (a pair of unmoved particles was checked at
  // their present positions), so its cost follows the overlaps left, not N.
  std::vector<char> is_active(n), is_moved(n);
  std::vector<int> active, moved;  // ascending indices
  auto all_moved = [&] {
    std::fill(is_moved.begin(), is_moved.end(), 1);
    moved.resize(n);
    for (int i = 0; i < n; ++i) moved[i] = i;
  };
  auto mark = [&](int i) {
    if (!is_moved[i]) is_moved[i] = 1, moved.push_back(i);
  };
  const int stages = 120;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_progress = t0;
  for (int s = 1; s <= stages + 60; ++s) {
    if (o.progress_seconds > 0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_progress).count() > o.progress_seconds) {
        std::fprintf(stderr, "densa pack: attempt %u, stage %d (radii grown over %d, then relaxed "
                     "at full size), radii at %.0f %%, %.0f s\n",
                     attempt + 1, s, stages, 100 * std::min(1.0, 0.3 + 0.7 * s / stages),
                     std::chrono::duration<double>(now - t0).count());
        last_progress = now;
      }
    }
    const double scale = std::min(1.0, 0.3 + 0.7 * s / stages);
    bool stale = s == 1;
    for (int i = 0; i < n; ++i) {
      r[i] = full[i] * scale;
      clamp_inside(x[i], r[i]);  // a grown sphere must stay inside the walls
      stale = stale || !near.valid_for(i, x[i], r[i]);
    }
    if (stale) near.build(x, r);
    all_moved();
    // Overlaps below a quarter of a stage's tolerance are left to the next stage (resolving
    // them would keep every particle of a contact chain moving); a resolved pair is pushed a
    // little past contact (a hundredth of the radius while growing, 1e-4 at full size), which
    // the next pushes of its neighbours use up before they make a new overlap.
    const double tol = scale < 1.0 ? 1e-2 : 1e-7, floor = scale < 1.0 ? 0.25 * tol : 0.0;
    const double gap = scale < 1.0 ? 1e-2 : 1e-4;
    for (int sweep = 0; sweep < 400; ++sweep) {
      // The flags swapped in as is_moved were cleared at the end of the last sweep.
      active.swap(moved);
      is_active.swap(is_moved);
      moved.clear();
      double worst = 0.0;
      for (int i : active) {
        near.for_near(i, [&](int j) {
          if (is_active[j] && j < i) return;  // seen from j's side
          const double ov = resolve(i, j, floor, gap);
          if (ov > 0) {
            worst = std::max(worst, ov);
            mark(i);
            mark(j);
          }
        });
      }
      for (int i : active) is_active[i] = 0;
      std::sort(moved.begin(), moved.end());
      stale = false;
      for (int i : moved)
        if (!near.valid_for(i, x[i], r[i])) stale = true;
      // Intermediate sizes need no exact relaxation (the next stage grows them again); only
      // the full size is relaxed to 1e-7 R.
      if (!stale && worst < tol) break;
      if (sweep % 50 == 49) {  // a small shake frees a jammed cluster
        for (int i = 0; i < n; ++i) {
          x[i] += 0.01 * r[i] * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
          clamp_inside(x[i], r[i]);
          stale = stale || !near.valid_for(i, x[i], r[i]);
        }
        all_moved();
      }
      if (stale) {
        near.build(x, r);
        all_moved();
      }
    }
    if (scale == 1.0) {
      double worst = 0.0;
      for_close_pairs(x, r, p.lo, p.hi, p.periodic, [&](int i, int j, const Eigen::Vector3d&, double d) {
        worst = std::max(worst, (r[i] + r[j] - d) / std::min(r[i], r[j]));
      });
      if (worst < 1e-6) {
        for (int k = 0; k < n; ++k) drawn[order[k]] = x[k];
        p.centres = std::move(drawn);
        p.validate(1e-5);
        if (attempt > 0) p.source += fmt::format(" (attempt {})", attempt + 1);
        return p;
      }
    }
  }
  return std::nullopt;
}
}  // namespace

// Deterministic for a seed: failed attempts are retried with derived seeds, and the attempt
// that succeeded is recorded in the packing's source.
Packing random_packing(const PackOptions& o) {
  o.validate();
  for (unsigned attempt = 0; attempt < 8; ++attempt)
    if (auto p = try_packing(o, attempt)) return *p;
  Packing p;
  p.radii.assign(o.count, o.radius);
  p.hi = o.box;
  if (o.density > 0) p.hi.setConstant(std::cbrt(p.solid_volume() / o.density));
  throw SimulationError(
      fmt::format("pack: could not place {} spheres at density {:.3f} without "
                  "overlap (seed {}); lower the density",
                  o.count, p.density(), o.seed));
}

}  // namespace densa::engine
