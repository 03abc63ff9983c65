#pragma once
// Stage 2 of a step: the local solid fraction rho_i = (4/3 pi R_i^3) / V_i that laws reading
// it (Harthong) see, from the power-Voronoi cells (dem/voronoi.hpp), and the policy that keeps
// it current without tessellating every step:
//   - a new tessellation when a particle moved `displacement` R_min off the box's affine map
//     since the last one, or the box volume changed by `volume` (log), or every `every` steps;
//   - unless a bound from the last cells' volumes and surfaces proves every cell still below
//     the law's rho threshold (the law ignores rho there);
//   - in between, every cell volume follows the motion to first order (the box stretch plus
//     each particle's non-affine displacement, voronoi.hpp voronoi::first_order_volume), updated when a
//     particle moved a tenth of the threshold and scaled with the box otherwise (`predict`
//     off: the cells only scale with the box);
//   - each refresh measures how far the rho the law read had drifted from the new cells.
#include <Eigen/Core>
#include <vector>

#include "dem/engine/scene.hpp"
#include "dem/voronoi/voronoi.hpp"

namespace densa::engine {

struct DensityPolicy {
  double displacement = 0.3;  // x R_min off the affine field
  double volume = 0.05;       // log volume change
  bool predict = true;        // first-order update between tessellations
  int every = 0;              // > 0: every k steps instead
  bool skip_below = true;     // no refresh while every cell is certainly below the threshold
  double threshold = 0.0;     // the law's rho threshold (0: unknown, always refresh)
  voronoi::Backend backend = voronoi::Backend::voro;
  bool used = true;  // false: the law reads no rho, and nothing of the packing is kept
};

// The drift of rho at refreshes and the work done, for the result and the curve metadata.
struct DensityStats {
  long tessellations = 0, predictions = 0, refreshes_skipped = 0;
  long exact_fallbacks = 0;  // tessellations CGAL made: voro++'s cells did not tile, or one was empty
  double seconds = 0.0;
  double jump_max = 0.0, jump_rms = 0.0, jump_mean = 0.0;
};

class LocalDensity {
 public:
  LocalDensity() = default;
  LocalDensity(const DensityPolicy& policy, const Particles& p, const Box& box, double rho_start,
               int threads);

  // Refreshes or updates rho for this step (called only once contacts exist).
  void update(long step, const Particles& p, const Box& box);

  const std::vector<double>& rho() const { return rho_local_; }
  // Positions at the last tessellation: the periodic wrap and the cell's affine remap move
  // them with the particles (neighbours.hpp, the boundary stage).
  std::vector<Eigen::Vector3d>& tessellated_positions() { return x_tess_; }
  DensityStats stats() const;

  // Checkpoint fields, one list for both directions (dem/io/checkpoint.hpp).
  template <class A>
  void fields(A& ar) {
    ar.field(volume_tess_);
    ar.field(seconds_);
    ar.field(tessellations_);
    ar.field(lo_tess_);
    ar.field(hi_tess_);
    ar.field(x_tess_);
    ar.field(rho_tess_);
    ar.field(rho_local_);
    ar.field(cells_.volume);
    ar.field(cells_.surface);
    ar.field(cells_.grad_self);
    ar.field(cells_.grad_box);
    ar.field(cells_.face_start);
    ar.field(cells_.faces);
    ar.field(jump_max_);
    ar.field(jump_sum2_);
    ar.field(jump_sum_);
    ar.field(volume_pred_);
    ar.field(jump_count_);
    ar.field(predictions_);
    ar.field(u_pred_);
    ar.field(rho_pred_);
    ar.field(refreshes_skipped_);
    ar.field(margin_);
    ar.field(exact_fallbacks_);
  }

 private:
  void tessellate(long step, const Particles& p, const Box& box);
  // The cells' surfaces and faces are read by the first-order update and by the rho0 bound
  // (which `every` never consults); without either the volumes suffice (the same volumes,
  // bit for bit, and voro++ then tracks no neighbours: 36 ms instead of 50 for 4000 cells).
  bool needs_faces() const {
    return policy_.predict || (policy_.skip_below && policy_.threshold > 0 && policy_.every == 0);
  }
  // A refresh is due by the policy (moved_ set as a side effect).
  bool refresh_due(long step, const Particles& p, const Box& box, double volume,
                   const Eigen::Vector3d& scale);
  // The first-order update; true when a cell moved too far for it (a refresh is needed).
  bool predict(double volume, const Eigen::Vector3d& scale, double r_min);

  DensityPolicy policy_;
  int threads_ = 1;
  voronoi::VoronoiResult cells_;  // power cells at the last tessellation, with their derivatives
  std::vector<double> rho_local_, rho_tess_;
  std::vector<Eigen::Vector3d> x_tess_;
  Eigen::Vector3d lo_tess_, hi_tess_;
  double volume_tess_ = 0.0;
  std::vector<Eigen::Vector3d> u_;  // displacement off the box's affine map since then
  double moved_ = 0.0;               // its largest norm this step
  // The last first-order update (at a tessellation: its own cells): u then, rho then, box
  // volume then.
  std::vector<Eigen::Vector3d> u_pred_;
  std::vector<double> rho_pred_;
  double volume_pred_ = 0.0;
  long predictions_ = 0, tessellations_ = 0, refreshes_skipped_ = 0, exact_fallbacks_ = 0;
  double jump_max_ = 0.0, jump_sum2_ = 0.0, jump_sum_ = 0.0;  // rho drift at refreshes
  long jump_count_ = 0;
  double margin_ = 0.0;  // image layer the last tessellation needed
  double seconds_ = 0.0;
};

}  // namespace densa::engine
