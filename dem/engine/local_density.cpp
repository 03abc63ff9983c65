#include "dem/engine/local_density.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "dem/common/parallel.hpp"

#include <fmt/format.h>

namespace densa::engine {

LocalDensity::LocalDensity(const DensityPolicy& policy, const Particles& p, const Box& box,
                           double rho_start, int threads)
    : policy_(policy), threads_(threads) {
  rho_local_.assign(p.size(), rho_start);
  rho_tess_ = rho_local_;
  volume_tess_ = box.volume();
  lo_tess_ = box.lo;
  hi_tess_ = box.hi;
  if (policy.used) x_tess_ = p.x;  // else empty: the boundary stage has nothing to carry
}

void LocalDensity::update(long step, const Particles& p, const Box& box) {
  const double volume = box.volume();
  const Eigen::Vector3d scale = box.size().cwiseQuotient(hi_tess_ - lo_tess_);
  bool refresh = refresh_due(step, p, box, volume, scale);
  if (!refresh && policy_.predict) refresh = predict(volume, scale, p.r_min);
  if (refresh) {
    tessellate(step, p, box);
    return;
  }
  // The last update (without `predict`: the tessellation itself) scaled with the box.
  const double ratio = volume_pred_ / volume;
  for_pass(threads_, p.size(), [&](int, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) rho_local_[i] = rho_pred_[i] * ratio;
  });
}

bool LocalDensity::refresh_due(long step, const Particles& p, const Box& box, double volume,
                               const Eigen::Vector3d& scale) {
  if (tessellations_ == 0) return true;
  moved_ = 0.0;
  if (policy_.every == 0 || policy_.predict) {
    // The periodic remap already carries x_tess along; walls scale the box about its moving
    // faces.
    u_.resize(p.size());
    moved_ = std::sqrt(largest_of(threads_, p.size(), 0.0, [&](std::size_t i) {
      const Eigen::Vector3d affine =
          box.is_periodic ? x_tess_[i]
                          : Eigen::Vector3d(box.lo + (x_tess_[i] - lo_tess_).cwiseProduct(scale));
      u_[i] = p.x[i] - affine;
      return u_[i].squaredNorm();
    }));
  }
  if (policy_.every > 0) return step % policy_.every == 0;
  const bool due = moved_ > policy_.displacement * p.r_min ||
                   std::log(volume_tess_ / volume) > policy_.volume;
  if (!due) return false;
  // The law reads rho only through max(0, rho - threshold): no refresh while every cell is
  // certainly below it (voronoi::rho_upper_bound, to first order in the motion).
  if (policy_.skip_below && policy_.threshold > 0) {
    const double J = volume / volume_tess_;
    const double upper = largest_of(threads_, p.size(), 0.0, [&](std::size_t i) {
      return voronoi::rho_upper_bound(rho_tess_[i], cells_.volume[i], cells_.surface[i], J, moved_,
                             p.r_max);
    });
    if (upper < policy_.threshold) {
      ++refreshes_skipped_;
      return false;
    }
  }
  return true;
}

bool LocalDensity::predict(double volume, const Eigen::Vector3d& scale, double r_min) {
  // Updated when a particle moved a tenth of the refresh threshold since the last update (the
  // staleness is then small against the first-order error), scaled with the box in between:
  // the update reads every face (about 15 per particle); made every step it added about a
  // quarter to the run time of a 2000-sphere compaction.
  const std::size_t n = u_.size();
  const double since = std::sqrt(largest_of(threads_, n, 0.0, [&](std::size_t i) {
    return (u_[i] - u_pred_[i]).squaredNorm();
  }));
  if (!(since > 0.1 * policy_.displacement * r_min)) return false;
  const Eigen::Vector3d e = scale - Eigen::Vector3d::Ones();
  const double J = volume / volume_tess_;
  // A cell predicted to lose half its affine volume: first order is no guide there.
  const bool lost = largest_of(threads_, n, 0.0, [&](std::size_t i) {
                      const double v = voronoi::first_order_volume(cells_, i, e, u_);
                      if (!(v > 0.5 * J * cells_.volume[i])) return 1.0;
                      rho_pred_[i] = rho_tess_[i] * cells_.volume[i] / v;
                      u_pred_[i] = u_[i];
                      return 0.0;
                    }) > 0.0;
  volume_pred_ = volume;
  ++predictions_;
  return lost;
}

void LocalDensity::tessellate(long step, const Particles& p, const Box& box) {
  const auto t0 = std::chrono::steady_clock::now();
  const voronoi::VoronoiBox vbox{box.lo, box.hi, box.periodic};
  const PeriodicCell cell = box.cell();
  std::vector<Eigen::Vector3d> c = p.x;
  for (auto& x : c)  // wrap periodic axes into the box
    for (int a = 0; a < 3; ++a)
      if (box.periodic[a]) x[a] = cell.wrap(x[a], a);
  // CGAL: the last certified layer, widened a little, is usually enough again (cells change
  // slowly).
  voronoi::VoronoiResult res;
  try {
    res = voronoi::power_cells(c, p.r, vbox,
                               {.backend = policy_.backend, .threads = threads_,
                                .derivatives = needs_faces(), .margin_hint = 1.1 * margin_});
  } catch (const voronoi::EmptyCellError& e) {  // name the particle as the user numbers it
    throw SimulationError(fmt::format("step {}: particle {} has an empty power cell (its sphere "
                                      "is hidden by its neighbours: overlaps beyond what the "
                                      "law allows)",
                                      step, p.original[e.particle]));
  } catch (const SimulationError& e) {
    throw SimulationError(fmt::format("step {}: {}", step, e.what()));
  }
  margin_ = res.needed_margin;
  if (policy_.backend == voronoi::Backend::voro && res.backend == voronoi::Backend::cgal) ++exact_fallbacks_;
  const std::size_t n = p.x.size();
  for (std::size_t i = 0; i < n; ++i)
    rho_tess_[i] = 4.0 / 3.0 * std::numbers::pi * p.r0[i] * p.r0[i] * p.r0[i] / res.volume[i];
  if (tessellations_ > 0)  // how far the rho the law read had drifted from the cells
    for (std::size_t i = 0; i < n; ++i) {
      const double jump = std::abs(rho_tess_[i] - rho_local_[i]);
      jump_max_ = std::max(jump_max_, jump);
      jump_sum2_ += jump * jump;
      jump_sum_ += rho_tess_[i] - rho_local_[i];
      ++jump_count_;
    }
  cells_ = std::move(res);
  rho_local_ = rho_tess_;
  rho_pred_ = rho_tess_;
  u_pred_.assign(n, Eigen::Vector3d::Zero());
  volume_tess_ = box.volume();
  volume_pred_ = volume_tess_;
  lo_tess_ = box.lo;
  hi_tess_ = box.hi;
  x_tess_ = p.x;
  ++tessellations_;
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

DensityStats LocalDensity::stats() const {
  DensityStats s;
  s.tessellations = tessellations_;
  s.predictions = predictions_;
  s.refreshes_skipped = refreshes_skipped_;
  s.exact_fallbacks = exact_fallbacks_;
  s.seconds = seconds_;
  s.jump_max = jump_max_;
  s.jump_rms = jump_count_ > 0 ? std::sqrt(jump_sum2_ / double(jump_count_)) : 0.0;
  s.jump_mean = jump_count_ > 0 ? jump_sum_ / double(jump_count_) : 0.0;
  return s;
}

}  // namespace densa::engine
