// The truncated sphere of volume-conserving particles against independent computations: the
// cap's closed form, a brute-force 2D quadrature of the chord lengths inside the cut ball
// (a different decomposition from the kernel's slices), and volume conservation itself.
#include <catch2/catch.hpp>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "dem/common/error.hpp"
#include "dem/common/truncated_sphere.hpp"

using namespace densa;
using common::CapPlane;

namespace {
constexpr double kPi = std::numbers::pi;

// Volume of {|x| <= R, n_k . x <= d_k for all k} by the midpoint rule over the disk
// x = R sin u, y = sqrt(R^2 - x^2) sin w (smooth at the rim): for each column the inside is an
// interval in z (the ball's chord cut by linear constraints). The planes are first turned by a
// generic rotation, so that none is vertical (a jump in (x, y) would make the rule first order).
double brute_volume(double R, std::vector<CapPlane> planes, int n = 1500) {
  const Eigen::Matrix3d turn =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  for (auto& p : planes) p.n = turn * p.n;
  const double h = kPi / n;
  double v = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = -kPi / 2 + (i + 0.5) * h, x = R * std::sin(u), rx = R * std::cos(u);
    for (int j = 0; j < n; ++j) {
      const double w = -kPi / 2 + (j + 0.5) * h, y = rx * std::sin(w), half = rx * std::cos(w);
      double lo = -half, hi = half;
      for (const auto& p : planes) {
        const double rest = p.d - p.n.x() * x - p.n.y() * y;  // n_z z <= rest
        if (std::abs(p.n.z()) < 1e-15) {
          if (rest < 0.0) hi = lo;
        } else if (p.n.z() > 0.0) {
          hi = std::min(hi, rest / p.n.z());
        } else {
          lo = std::max(lo, rest / p.n.z());
        }
      }
      if (hi > lo) v += (hi - lo) * R * std::cos(u) * rx * std::cos(w) * h * h;  // dx dy
    }
  }
  return v;
}
CapPlane plane(Eigen::Vector3d n, double d) { return {n.normalized(), d}; }
}  // namespace

TEST_CASE("cap: closed form of a spherical cap", "[common][truncated]") {
  const double R = 2.0, d = 1.2, c = R - d;
  CHECK(common::cap(R, d).volume == Approx(kPi * c * c * (3 * R - c) / 3).epsilon(1e-15));
  CHECK(common::cap(R, d).free_area == Approx(2 * kPi * R * c).epsilon(1e-15));
  CHECK(common::cap(R, 2.5).volume == 0.0);
}

TEST_CASE("double_cap: two overlapping caps against the brute-force volume", "[common][truncated]") {
  const double R = 1.0;
  // Orthogonal (simple cubic), oblique (BCC-like 70.5 deg, FCC 60 deg), near-parallel.
  const std::vector<std::pair<CapPlane, CapPlane>> cases{
      {plane({0, 0, 1}, 0.55), plane({1, 0, 0}, 0.6)},
      {plane({1, 1, 1}, 0.7), plane({1, -1, 1}, 0.75)},
      {plane({1, 1, 0}, 0.6), plane({1, 0, 1}, 0.65)},
      {plane({0, 0, 1}, 0.5), plane({0.05, 0, 1}, 0.52)},
  };
  for (const auto& [a, b] : cases) {
    // Ball minus the two caps plus their common part: the region inside both planes.
    const double kernel = 4.0 / 3.0 * kPi - common::cap(R, a.d).volume - common::cap(R, b.d).volume +
                          common::double_cap(R, a, b).volume;
    CHECK(kernel == Approx(brute_volume(R, {a, b})).epsilon(1e-6));
  }
  // Disjoint caps (far apart) have no common part.
  CHECK(common::double_cap(R, plane({0, 0, 1}, 0.9), plane({1, 0, 0}, 0.9)).volume == Approx(0.0).margin(1e-15));
}

TEST_CASE("double_cap: the free area is the derivative of the volume in R", "[common][truncated]") {
  const CapPlane a = plane({1, 1, 1}, 0.7), b = plane({1, -1, 1}, 0.75);
  std::vector<CapPlane> planes{a, b, plane({-1, 0, 0.2}, 0.8)};
  const double R = 1.05, e = 1e-6;
  const double dv = (common::clipped_sphere(R + e, planes).volume - common::clipped_sphere(R - e, planes).volume) / (2 * e);
  CHECK(common::clipped_sphere(R, planes).free_area == Approx(dv).epsilon(1e-7));
}

TEST_CASE("free_radius: the cut ball keeps the particle's volume", "[common][truncated]") {
  // Sphere of radius 1 in a closed die cell (box half-edges 1, 1, 0.6): the adjacent caps meet.
  const double r0 = 1.0;
  std::vector<CapPlane> box;
  for (int k = 0; k < 3; ++k)
    for (const double s : {1.0, -1.0}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[k] = s;
      box.push_back({n, k == 2 ? 0.6 : 1.0});
    }
  const double R = common::free_radius(r0, box);
  CHECK(R > 1.0);
  CHECK(brute_volume(R, box) == Approx(4.0 / 3.0 * kPi).epsilon(1e-6));
  // No contact plane inside the ball: nothing to conserve, the radius stays.
  CHECK(common::free_radius(r0, std::vector<CapPlane>{plane({0, 0, 1}, 1.2)}) == r0);
  // The die cell has no point beyond three planes; a cell too small for the particle's volume
  // (rho > 1) does, at whatever radius the second-order volume gives: the limit is detected.
  CHECK_FALSE(common::beyond_three_planes(R, box));
  std::vector<CapPlane> tight = box;
  for (auto& p : tight) p.d = 0.7;
  double rt = 0.0;
  try {
    rt = common::free_radius(r0, tight);
  } catch (const SimulationError&) {
    rt = -1.0;  // no free surface left: refused, also acceptable
  }
  if (rt > 0.0) CHECK(common::beyond_three_planes(rt, tight));
}

TEST_CASE("One Newton step a step tracks the free radius", "[truncated]") {
  const double r0 = 1.0;
  // Fixed planes (slopes 0): repeated steps from R0 reach free_radius's root.
  std::vector<CapPlane> planes{{Eigen::Vector3d(0, 0, 1), 0.8}, {Eigen::Vector3d(1, 0, 0), 0.85},
                               {Eigen::Vector3d(0, 0, -1), 0.9}};
  const std::vector<double> none(planes.size(), 0.0);
  for (double beta : {1.0, 0.5}) {
    double R = r0;
    for (int k = 0; k < 8; ++k) R = free_radius_step(r0, planes, none, R, beta).radius;
    CHECK(R == Approx(free_radius(r0, planes, 0.0, beta)).epsilon(1e-12));
  }
  // No plane inside the ball: back to R0, no gain.
  const std::vector<CapPlane> far{{Eigen::Vector3d(0, 0, 1), 1.2}};
  const auto s = free_radius_step(r0, far, std::vector<double>{0.5}, 1.1);
  CHECK(s.radius == r0);
  CHECK(s.gain == 0.0);
  // A plane whose distance grows with R (a radical plane, d = d0 + (R^2 - R_last^2) / (2 D)):
  // the steps reach the root of the coupled problem, which one solve at the last R misses.
  const double D = 1.7;
  auto coupled = [&](double R) {
    return std::vector<CapPlane>{{Eigen::Vector3d(0, 0, 1), (D * D + R * R - r0 * r0) / (2 * D)},
                                 {Eigen::Vector3d(0, 0, -1), 0.8}};
  };
  double R = r0;
  for (int k = 0; k < 10; ++k) {
    const auto pl = coupled(R);
    R = free_radius_step(r0, pl, std::vector<double>{R / D, 0.0}, R).radius;
  }
  const auto pl = coupled(R);
  CHECK(clipped_sphere(R, pl).volume == Approx(4.0 / 3.0 * std::numbers::pi).epsilon(1e-12));
}
