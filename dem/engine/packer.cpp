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
}

namespace {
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
  const std::vector<double> full = p.radii;
  auto clamp_inside = [&](Eigen::Vector3d& x, double r) {
    for (int a = 0; a < 3; ++a) {
      if (p.periodic[a]) {
        x[a] -= box[a] * std::floor(x[a] / box[a]);
      } else {
        x[a] = std::clamp(x[a], r, box[a] - r);
      }
    }
  };
  for (int i = 0; i < o.count; ++i) {
    Eigen::Vector3d x(u(rng) * box.x(), u(rng) * box.y(), u(rng) * box.z());
    clamp_inside(x, full[i]);
    p.centres.push_back(x);
  }
  // Grow the radii in stages, pushing overlapping pairs apart (each by half the overlap).
  std::vector<double> r(full.size());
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
    for (std::size_t i = 0; i < r.size(); ++i) {
      r[i] = full[i] * scale;
      clamp_inside(p.centres[i], r[i]);  // a grown sphere must stay inside the walls
    }
    for (int sweep = 0; sweep < 400; ++sweep) {
      // Gauss-Seidel: each overlap is removed at once; a particle held by a wall leaves the
      // whole correction to its partner.
      double worst = 0.0;
      for_close_pairs(p.centres, r, p.lo, p.hi, p.periodic,
                      [&](int i, int j, const Eigen::Vector3d&, double) {
                        Eigen::Vector3d d = p.centres[j] - p.centres[i];
                        for (int a = 0; a < 3; ++a)
                          if (p.periodic[a]) d[a] -= box[a] * std::nearbyint(d[a] / box[a]);
                        const double dist = d.norm();
                        const double ov = r[i] + r[j] - dist;
                        if (ov <= 0) return;
                        worst = std::max(worst, ov / std::min(r[i], r[j]));
                        const Eigen::Vector3d n = dist > 0 ? Eigen::Vector3d(d / dist)
                                                           : Eigen::Vector3d(1, 0, 0);
                        const Eigen::Vector3d xi = p.centres[i], xj = p.centres[j];
                        p.centres[i] -= 0.5 * 1.02 * ov * n;
                        p.centres[j] += 0.5 * 1.02 * ov * n;
                        clamp_inside(p.centres[i], r[i]);
                        clamp_inside(p.centres[j], r[j]);
                        // What a wall held back, the partner takes.
                        const double moved = (p.centres[j] - xj).dot(n) - (p.centres[i] - xi).dot(n);
                        const double rest = 1.02 * ov - moved;
                        if (rest > 1e-3 * ov) {
                          p.centres[i] -= 0.5 * rest * n;
                          p.centres[j] += 0.5 * rest * n;
                          clamp_inside(p.centres[i], r[i]);
                          clamp_inside(p.centres[j], r[j]);
                        }
                      });
      // Intermediate sizes need no exact relaxation (the next stage grows them again); only
      // the full size is relaxed to 1e-7 R. Relaxing every stage fully cost 5x the time.
      if (worst < (scale < 1.0 ? 1e-2 : 1e-7)) break;
      if (sweep % 50 == 49)  // a small shake frees a jammed cluster
        for (std::size_t i = 0; i < p.centres.size(); ++i) {
          p.centres[i] += 0.01 * r[i] * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
          clamp_inside(p.centres[i], r[i]);
        }
    }
    if (scale == 1.0) {
      double worst = 0.0;
      for_close_pairs(p.centres, r, p.lo, p.hi, p.periodic,
                      [&](int i, int j, const Eigen::Vector3d&, double d) {
                        worst = std::max(worst, (r[i] + r[j] - d) / std::min(r[i], r[j]));
                      });
      if (worst < 1e-6) {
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
