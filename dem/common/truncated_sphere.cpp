#include "dem/common/truncated_sphere.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "dem/common/error.hpp"

namespace densa::inline common {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kNodes = 24;

// Gauss-Legendre nodes and weights on [0, 1] (Newton on P_n from Chebyshev guesses).
struct GaussLegendre {
  std::array<double, kNodes> x{}, w{};
  GaussLegendre() {
    for (int i = 0; i < kNodes; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (kNodes + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= kNodes; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = kNodes * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      x[i] = 0.5 * (1.0 - z);
      w[i] = 1.0 / ((1.0 - z * z) * dp * dp);  // = 2/((1-z^2) P'^2) on [-1,1], halved
    }
  }
};
const GaussLegendre& gauss() {
  static const GaussLegendre g;
  return g;
}

}  // namespace

ClippedSphere cap(double R, double d) {
  const double c = R - d;
  if (!(c > 0.0)) return {};
  if (c >= 2.0 * R) return {4.0 / 3.0 * kPi * R * R * R, 4.0 * kPi * R * R};
  return {kPi * c * c * (3.0 * R - c) / 3.0, 2.0 * kPi * R * c};
}

ClippedSphere double_cap(double R, const CapPlane& a, const CapPlane& b) {
  if (!(a.d < R) || !(b.d < R)) return {};
  const double c = std::clamp(a.n.dot(b.n), -1.0, 1.0);
  const double sn = std::sqrt(std::max(0.0, 1.0 - c * c));
  if (sn < 1e-12) return c > 0.0 ? cap(R, std::max(a.d, b.d)) : ClippedSphere{};
  // The caps meet only if the angle between the normals is below the sum of their half-angles
  // alpha + beta (cos alpha = d_a / R), in [0, pi]: cos of the angle above cos(alpha + beta).
  const double sa = std::sqrt(std::max(0.0, R * R - a.d * a.d)), sb = std::sqrt(std::max(0.0, R * R - b.d * b.d));
  if (c * R * R <= a.d * b.d - sa * sb) return {};
  // Slices s = x.n_a in [d_a, R]: disks of radius r; plane b cuts each at y0 along the part of
  // n_b normal to n_a. The segment beyond y0 changes form where y0 = +-r: split there.
  auto y0 = [&](double s) { return (b.d - s * c) / sn; };
  std::array<double, 4> cuts{a.d, R, a.d, a.d};
  int nc = 2;
  const double q = sn * std::sqrt(std::max(0.0, R * R - b.d * b.d));
  for (const double s : {b.d * c - q, b.d * c + q})
    if (s > a.d && s < R) cuts[nc++] = s;
  std::sort(cuts.begin(), cuts.begin() + nc);
  ClippedSphere out;
  const auto& g = gauss();
  for (int p = 0; p + 1 < nc; ++p) {
    const double lo = cuts[p], hi = cuts[p + 1], len = hi - lo;
    if (!(len > 0.0)) continue;
    // s = lo + len (3 tau^2 - 2 tau^3): the segment's (y0 - r)^(3/2) behaviour at the cuts
    // becomes smooth, so the Gauss rule converges fast.
    for (int i = 0; i < kNodes; ++i) {
      const double t = g.x[i];
      const double s = lo + len * t * t * (3.0 - 2.0 * t);
      const double ds = len * 6.0 * t * (1.0 - t) * g.w[i];
      const double r2 = std::max(0.0, R * R - s * s), r = std::sqrt(r2), y = y0(s);
      double area, angle;
      if (y >= r) {
        area = angle = 0.0;
      } else if (y <= -r) {
        area = kPi * r2;
        angle = 2.0 * kPi;
      } else {
        const double phi = std::acos(y / r);
        area = r2 * phi - y * std::sqrt(std::max(0.0, r2 - y * y));
        angle = 2.0 * phi;
      }
      out.volume += area * ds;
      out.free_area += R * angle * ds;  // sphere area element R ds dphi (Archimedes)
    }
  }
  return out;
}

ClippedSphere clipped_sphere(double R, std::span<const CapPlane> planes) {
  ClippedSphere out{4.0 / 3.0 * kPi * R * R * R, 4.0 * kPi * R * R};
  for (std::size_t k = 0; k < planes.size(); ++k) {
    if (!(planes[k].d < R)) continue;
    const ClippedSphere ck = cap(R, planes[k].d);
    out.volume -= ck.volume;
    out.free_area -= ck.free_area;
    for (std::size_t l = k + 1; l < planes.size(); ++l) {
      if (!(planes[l].d < R)) continue;
      const ClippedSphere ckl = double_cap(R, planes[k], planes[l]);
      out.volume += ckl.volume;
      out.free_area += ckl.free_area;
    }
  }
  return out;
}

bool hidden_plane(double R, std::span<const CapPlane> planes, std::size_t k) {
  const CapPlane& p = planes[k];
  if (!(p.d < R)) return false;
  const double a = std::sqrt(R * R - p.d * p.d);
  for (std::size_t l = 0; l < planes.size(); ++l) {
    if (l == k) continue;
    const double c = std::clamp(planes[l].n.dot(p.n), -1.0, 1.0);
    // The disk's nearest point to plane l: n_l . x = d_k c - a sqrt(1 - c^2).
    if (p.d * c - a * std::sqrt(std::max(0.0, 1.0 - c * c)) > planes[l].d) return true;
  }
  return false;
}

bool beyond_three_planes(double R, std::span<const CapPlane> planes) {
  const std::size_t n = planes.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (!(planes[i].d < R)) continue;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!(planes[j].d < R)) continue;
      for (std::size_t k = j + 1; k < n; ++k) {
        if (!(planes[k].d < R)) continue;
        Eigen::Matrix3d m;
        m << planes[i].n.transpose(), planes[j].n.transpose(), planes[k].n.transpose();
        const Eigen::Vector3d rhs(planes[i].d, planes[j].d, planes[k].d);
        const auto lu = m.fullPivLu();
        if (lu.rank() < 3) continue;
        if (lu.solve(rhs).squaredNorm() < R * R) return true;
      }
    }
  }
  return false;
}

double free_radius(double r0, std::span<const CapPlane> planes, double guess, double beta) {
  const double v0 = 4.0 / 3.0 * kPi * r0 * r0 * r0;
  if (!(beta > 0.0)) return r0;
  auto f = [&](double R) {
    ClippedSphere c = clipped_sphere(R, planes);
    if (beta < 1.0) {
      c.volume = beta * c.volume + (1.0 - beta) * 4.0 / 3.0 * kPi * R * R * R;
      c.free_area = beta * c.free_area + (1.0 - beta) * 4.0 * kPi * R * R;
    }
    return c;
  };
  double lo = r0, hi = std::max(guess, r0);
  ClippedSphere at_lo = f(lo);
  if (at_lo.volume >= v0 * (1.0 - 1e-15)) return r0;  // no cap: the free radius is R0
  // Bracket: grow hi until the cut ball holds the volume; the free area must stay positive.
  ClippedSphere at_hi = f(hi);
  for (int i = 0; at_hi.volume < v0; ++i) {
    if (at_hi.free_area <= 0.0 || i > 60)
      throw SimulationError(fmt::format(
          "volume-conserving particle of radius {:.6g}: its {} contact planes leave no free "
          "surface at radius {:.6g} (the truncated-sphere picture fails: the particle fills its cell)",
          r0, planes.size(), hi));
    lo = hi;
    at_lo = at_hi;
    hi = hi + std::max(0.01 * r0, (v0 - at_hi.volume) / at_hi.free_area * 1.5);
    at_hi = f(hi);
  }
  // Newton (dV/dR = free area), kept inside [lo, hi].
  double R = std::clamp(guess > 0.0 ? guess : hi, lo, hi);
  for (int it = 0; it < 100; ++it) {
    const ClippedSphere v = f(R);
    const double g = v.volume - v0;
    (g < 0.0 ? lo : hi) = R;
    double next = v.free_area > 0.0 ? R - g / v.free_area : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - R) <= 1e-15 * r0 || hi - lo <= 1e-15 * r0) {
      R = next;
      break;
    }
    R = next;
  }
  return R;
}

RadiusStep free_radius_step(double r0, std::span<const CapPlane> planes, std::span<const double> dd_dR,
                            double R, double beta) {
  if (!(beta > 0.0)) return {r0, 0.0};
  R = std::max(R, r0);
  bool cut = false;
  for (const auto& q : planes) cut = cut || q.d < R;
  if (!cut) return {r0, 0.0};  // no cap: the volume is that of the ball of radius R >= R0
  const double v0 = 4.0 / 3.0 * kPi * r0 * r0 * r0;
  const ClippedSphere c = clipped_sphere(R, planes);
  const double volume = beta * c.volume + (1.0 - beta) * 4.0 / 3.0 * kPi * R * R * R;
  const double free = beta * c.free_area + (1.0 - beta) * 4.0 * kPi * R * R;
  double disks = 0.0, coupled = 0.0;
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const double a = kPi * std::max(0.0, R * R - planes[k].d * planes[k].d);
    disks += a;
    coupled += a * dd_dR[k];
  }
  const double slope = free + beta * coupled;
  double next = R - (volume - v0) / slope;
  if (!(free > 0.0) || !(slope > 0.0) || !std::isfinite(next)) {
    next = free_radius(r0, planes, R, beta);  // throws when no free surface is left
    const ClippedSphere cn = clipped_sphere(next, planes);
    const double fn = beta * cn.free_area + (1.0 - beta) * 4.0 * kPi * next * next;
    return {next, fn > 0.0 ? beta * disks / fn : 0.0};
  }
  return {std::max(next, r0), beta * disks / free};
}

}  // namespace densa::common
