#pragma once
// Volume-conserving particles (docs/physics.md, "Volume-conserving particles"): a plastically
// flattened particle keeps its volume, so its free surface moves outwards. The particle is the
// ball of its free radius R cut by its contact planes (Arzt 1982): the radical plane of each
// pair (the face of the power cell with weights R^2, the plane h = delta/2 of equal spheres) and
// the wall itself for a wall contact. R is the root of
//   V(R) = 4/3 pi R^3 - sum_k cap(R, d_k) + sum_{k<l} cap2(R, k, l) = 4/3 pi R0^3,
// inclusion-exclusion to second order: exact while no point of the ball lies beyond three
// contact planes (in a simple-cubic cell, never before rho = 1). dV/dR is the free surface
// area, so the Newton step is Arzt's rule: the displaced volume spread over the free surface.
#include <Eigen/Core>
#include <span>

namespace densa::inline common {

// A contact plane of a particle: unit outward normal n, distance d >= 0 from the centre.
struct CapPlane {
  Eigen::Vector3d n{0.0, 0.0, 1.0};
  double d = 0.0;
};

// The ball of radius R cut by the planes: its volume and its free (spherical) surface area,
// the derivative of the volume with respect to R at fixed planes.
struct ClippedSphere {
  double volume = 0.0;
  double free_area = 0.0;
};

// The cap of the ball of radius R beyond one plane at distance d: volume and spherical area.
ClippedSphere cap(double R, double d);
// The part of the ball beyond both planes a and b: volume and spherical area (a 1D integral
// over slices normal to a, split where the slice's segment changes form: exact to ~1e-13).
ClippedSphere double_cap(double R, const CapPlane& a, const CapPlane& b);
// The ball cut by all the planes, to second order in the planes (see above).
ClippedSphere clipped_sphere(double R, std::span<const CapPlane> planes);

// True when plane k's contact disk (radius sqrt(R^2 - d_k^2)) lies wholly beyond another of
// the planes: the contact is hidden behind another one (the particle's image two cells away
// through its first image, say) and carries no force; its cap adds no volume to remove.
bool hidden_plane(double R, std::span<const CapPlane> planes, std::size_t k);

// True when three of the planes meet at a point inside the ball of radius R: the region beyond
// three planes is then not empty and the second-order volume is not exact.
bool beyond_three_planes(double R, std::span<const CapPlane> planes);

// The free radius R >= R0 at which the cut ball holds the volume 4/3 pi R0^3 (Newton from
// `guess`, safeguarded by bisection). With a fraction beta < 1 only that part of the volume the
// planes cut off moves to the free surface, (1 - beta) 4/3 pi R^3 + beta V(R) = 4/3 pi R0^3
// (beta = 1: the volume is conserved; beta = 0: R = R0). Throws SimulationError when the planes leave less than
// the particle's volume (no free surface left). Where three planes meet inside the ball
// (beyond_three_planes: a particle in a box corner, or nearly filling its cell) the third-order
// term is left out: the cut volume is then overestimated by the part beyond three planes, and
// the radius grows a little less than exact conservation asks.
double free_radius(double r0, std::span<const CapPlane> planes, double guess = 0.0,
                   double beta = 1.0);

// One Newton step of the free radius from R, for a particle whose own radius moves its planes:
// d_k(R) with slope dd_dR[k] = d d_k / d R (R / D for the radical plane of a pair with another
// particle, 0 for a wall or the particle's own periodic image). The step's slope is the free
// area plus beta sum A_k dd_dR[k] (A_k the contact disk's area): the particle's own radius is
// implicit, its neighbours' stay where they are. Applied once a step from the last radius this
// tracks the root as the planes move (the residual is that of the present planes, so errors do
// not add up), and the coupling through the neighbours, beta A_kl dd_dR / slope, stays below 1
// where the fixed-point iteration R <- free_radius(planes(R)) has it at ~ beta sum A_k / A_free,
// which exceeds 1 in dense packings (bench/logs/vc-dem-2026-12-16.txt). Also returns the
// radius's response to one plane, gain = beta sum A_k / A_free at R. Falls back to free_radius
// (and its errors) when the cut ball has no free surface left at R.
struct RadiusStep {
  double radius = 0.0;
  double gain = 0.0;
};
RadiusStep free_radius_step(double r0, std::span<const CapPlane> planes, std::span<const double> dd_dR,
                            double R, double beta = 1.0);

}  // namespace densa::common
