#pragma once
// Single-particle compactions of a lattice of equal spheres (Harthong-style unit cells).
//
// One sphere and its contacts with its own periodic images in a cubic cell (SC, BCC, FCC),
// deformed along a diagonal strain path. Exact by symmetry: no time integration, no contact
// search, no Voronoi (the Voronoi cell of a Bravais lattice is its Wigner-Seitz cell, so the
// local solid fraction is the cell's own, rho = basis * 4/3 pi R^3 / (Lx Ly Lz)).
//
// For each contact k with branch vector l_k = diag(L) u_k: delta_k = 2R - |l_k|, R* = R/2.
// Total laws (Hertz, Storåkers) are evaluated at each output point (Storåkers' history
// delta_max is updated there). The incremental Harthong law is integrated exactly along the
// path, F = int 2 sigma0 R S(h(t)/R, rho(t)) h'(t) dt over the loading parts (h above its
// running maximum), by adaptive Gauss-Kronrod quadrature (7-point Kronrod with its embedded
// 3-point Gauss rule as error estimate; an interval is halved until the estimate is below
// rel_tol |F|): the "density steps with step-size control".
// Stress (Love-Weber, compression positive): sigma = (basis / (Lx Ly Lz)) sum_k F_k n_k (x) l_k
// over one of each +-l pair.
//
// Templated on the scalar so that fit/ gets exact derivatives of a whole curve with respect
// to the Harthong coefficients (the path geometry stays in double: it does not depend on them).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <unordered_map>
#include <variant>
#include <vector>

#include "dem/common/error.hpp"
#include "dem/common/law_model.hpp"
#include "dem/laws/scalar.hpp"
#include "dem/common/periodic_cell.hpp"
#include "dem/common/truncated_sphere.hpp"
#include "unitcell/lattice.hpp"
#include "unitcell/strain_path.hpp"

namespace densa::unitcell {

struct UnitCellOptions {
  Lattice lattice = Lattice::sc;
  double radius = 0.15e-3;  // sphere radius R [m]; stresses do not depend on it
  // Volume-conserving particle (docs/physics.md): the free radius grows so that the sphere cut
  // by its contact planes keeps its volume, and the law acts on the grown radius.
  bool volume_conserving = false;
  double surface_fraction = 1.0;  // of the cut-off volume that moves to the free surface, [0, 1]
  double rel_tol = 1e-10;   // quadrature tolerance of the incremental law, relative to |F|
  int max_depth = 24;       // interval halvings allowed below one output interval

  void validate() const;
};

template <class T>
struct UnitCellPoint {
  double t = 0.0;                  // cumulative path parameter (log strain)
  double rho = 0.0;                // relative density of the cell
  std::array<T, 3> stress{};       // sxx, syy, szz [Pa], compression positive
  std::vector<T> force;            // per contact pair [N]
  std::vector<double> h_over_r;    // per contact pair: indentation h/R (the law's convention)
  double free_radius = 1.0;        // R/R0: the grown free radius of a volume-conserving sphere
  T pressure() const { return (stress[0] + stress[1] + stress[2]) / T(3.0); }
};

template <class T>
struct UnitCellCurve {
  std::vector<std::string> labels;  // contact pair labels, as lattice_info().labels
  std::vector<UnitCellPoint<T>> points;
  bool rho_capped = false;  // the Harthong guard rho_cap was reached
  long evaluations = 0;     // law stiffness evaluations (for benchmarks)
  double h_per_overlap = 0.5;  // h/delta of h_over_r: the law's convention, delta/2 otherwise
  bool volume_conserving = false;  // points carry the grown free radius
};

// Free radii of a volume-conserving sphere along one path of one lattice, by path parameter:
// the geometry does not depend on the law, so a fit that runs the same path again reuses them.
struct FreeRadiusCache {
  std::unordered_map<double, std::pair<double, double>> at;  // t -> (R, dR/dt)
};

namespace detail {

// Path geometry of the lattice, all in double.
struct CellGeometry {
  const LatticeInfo* info;
  double radius;      // R0: the particle's volume is 4/3 pi R0^3
  bool volume_conserving = false;
  double surface_fraction = 1.0;
  PeriodicCell cell;  // edges at the start of the current segment, its direction as the rate
  mutable double last_free_radius = 0.0;  // Newton's start for the next free radius
  FreeRadiusCache* cache = nullptr;
  double t_offset = 0.0;  // path parameter at the start of the current segment

  Eigen::Vector3d edges_at(double t) const { return cell.size_after(t); }
  double rho_of(const Eigen::Vector3d& e) const {
    return info->basis * (4.0 / 3.0) * laws::kPi * radius * radius * radius / e.prod();
  }
  double rho(double t) const { return rho_of(edges_at(t)); }
  Eigen::Vector3d branch(int k, double t) const {
    return edges_at(t).cwiseProduct(info->contacts[k]);
  }
  // The free radius for cell edges e: R0, or the volume-conserving root (the contact planes
  // are the bisectors of the branch vectors, both signs, of the modelled shells).
  double free_radius_of(const Eigen::Vector3d& e) const {
    if (!volume_conserving) return radius;
    std::vector<CapPlane> planes;
    for (const auto& u : info->contacts) {
      const Eigen::Vector3d l = e.cwiseProduct(u);
      const double len = l.norm();
      if (0.5 * len >= 2.0 * radius) continue;  // too far to ever cut the sphere
      planes.push_back({l / len, 0.5 * len});
      planes.push_back({-l / len, 0.5 * len});
    }
    last_free_radius = common::free_radius(radius, planes, last_free_radius, surface_fraction);
    return last_free_radius;
  }
  // R and dR/dt at t of the current segment (dR/dt by central differences of the root, which
  // is converged to rounding), memoised in `cache` by the path parameter when given.
  std::pair<double, double> free_radius_at(double t) const {
    if (!volume_conserving) return {radius, 0.0};
    const double key = t_offset + t;
    if (cache) {
      const auto it = cache->at.find(key);
      if (it != cache->at.end()) return it->second;
    }
    const double e = 1e-6;
    const double r = free_radius_of(edges_at(t));
    const double keep = last_free_radius;
    const double rate = (free_radius_of(edges_at(t + e)) - free_radius_of(edges_at(t - e))) / (2.0 * e);
    last_free_radius = keep;
    if (cache) cache->at.emplace(key, std::pair{r, rate});
    return {r, rate};
  }
  double free_radius(double t) const { return free_radius_at(t).first; }
  double free_radius_rate(double t) const { return free_radius_at(t).second; }
  double overlap(int k, double t) const { return 2.0 * free_radius(t) - branch(k, t).norm(); }
  // True when contacts k and q have the same overlap at every t of the segment: the same
  // multiset of (d_i, (L_i u_i)^2), since |l|^2 = sum_i (L_i u_i)^2 exp(2 d_i t).
  bool same_history_geometry(int k, int q) const {
    auto key = [&](int c) {
      std::array<std::pair<double, double>, 3> v;
      for (int i = 0; i < 3; ++i) {
        const double l = cell.size[i] * info->contacts[c][i];
        v[i] = {cell.strain_rate[i], l * l};
      }
      std::sort(v.begin(), v.end());
      return v;
    };
    return key(k) == key(q);
  }
  // d delta / dt = -d|l|/dt = -(sum_i d_i l_i^2)/|l|
  double overlap_rate(int k, double t) const {
    const Eigen::Vector3d l = branch(k, t);
    return 2.0 * free_radius_rate(t) - (cell.strain_rate.dot(l.cwiseProduct(l))) / l.norm();
  }
};

// Gauss-Kronrod 3-7: the 7-point Kronrod rule and its embedded 3-point Gauss rule.
inline constexpr std::array<double, 7> kKronrodX{-0.9604912687080203, -0.7745966692414834,
                                                 -0.4342437493468026, 0.0,
                                                 0.4342437493468026,  0.7745966692414834,
                                                 0.9604912687080203};
inline constexpr std::array<double, 7> kKronrodW{0.1046562260264673, 0.2684880898683334,
                                                 0.4013974147759622, 0.4509165386584741,
                                                 0.4013974147759622, 0.2684880898683334,
                                                 0.1046562260264673};
inline constexpr std::array<double, 7> kGauss3W{0.0, 0.5555555555555556, 0.0, 0.8888888888888888,
                                                0.0, 0.5555555555555556, 0.0};

// Integrates an incremental law (laws::Harthong: dF = loading_slope dh above the running
// maximum of h) for one contact along the path geometry.
template <class L, class T>
struct IncrementalIntegrator {
  const CellGeometry& g;
  const typename L::template Params<T>& p;
  const UnitCellOptions& opt;
  int k;
  double per;  // dh/ddelta
  long* evaluations;
  bool* capped;

  double h(double t) const { return per * g.overlap(k, t); }
  double h_rate(double t) const { return per * g.overlap_rate(k, t); }

  // dF/dt = dF/dh(h/R, rho) h'(t), geometry from one evaluation of the cell edges.
  T integrand(double t) const {
    ++*evaluations;
    const Eigen::Vector3d edges = g.edges_at(t);
    const double rho = g.rho_of(edges);
    const Eigen::Vector3d l = edges.cwiseProduct(g.info->contacts[k]);
    const double len = l.norm();
    const auto [R, dr] = g.free_radius_at(t);
    const double hh = per * (2.0 * R - len);
    const double rate = per * (2.0 * dr - g.cell.strain_rate.dot(l.cwiseProduct(l)) / len);
    const auto [slope, at_cap] = L::loading_slope(hh / R, rho, R, p);
    if (at_cap) *capped = true;
    return T(rate) * slope;
  }
  // Kronrod estimate of the integral over [a, b] and |Kronrod - Gauss| as its error bound.
  std::pair<T, double> rule(double a, double b) const {
    const double c = 0.5 * (a + b), r = 0.5 * (b - a);
    T kronrod = T(0.0);
    double gauss = 0.0;
    for (int i = 0; i < 7; ++i) {
      const T f = integrand(c + r * kKronrodX[i]);
      kronrod += T(kKronrodW[i] * r) * f;
      gauss += kGauss3W[i] * r * laws::scalar_of(f);
    }
    return {kronrod, std::abs(laws::scalar_of(kronrod) - gauss)};
  }
  T adaptive(double a, double b, double scale, int depth) const {
    const auto [value, err] = rule(a, b);
    // Relative to the force reached, with a floor of 1e-3 sigma0 R^2 so that a vanishing
    // integral does not demand endless halving.
    const double floor = 1e-3 * laws::scalar_of(p.sigma0) * g.radius * g.radius;
    // The free radius's rate comes from differences of a root: ask no more than 1e-8 of it.
    const double tol = g.volume_conserving ? std::max(opt.rel_tol, 1e-8) : opt.rel_tol;
    if (depth >= opt.max_depth || err <= tol * (scale + std::abs(laws::scalar_of(value)) + floor))
      return value;
    const double m = 0.5 * (a + b);
    return adaptive(a, m, scale, depth + 1) + adaptive(m, b, scale, depth + 1);
  }

  // Advances the state over [a, b]. Splits where h is not monotone, so that the loading part
  // (h above its running maximum) starts at the crossing of h_max, found by bisection.
  void advance(double a, double b, typename L::template State<T>& s, int depth = 0) const {
    const double ra = h_rate(a), rb = h_rate(b);
    if (ra * rb < 0.0 && depth < opt.max_depth) {
      const double m = 0.5 * (a + b);
      advance(a, m, s, depth + 1);
      advance(m, b, s, depth + 1);
      return;
    }
    const double hb = h(b), hmax = laws::scalar_of(s.h_max);
    if (!(hb > hmax) || hb <= 0.0) return;  // elastic branch (or no contact): no new loading
    double lo = a;
    if (h(a) < hmax) {  // crossing of the running maximum inside [a, b]
      double hi = b;
      for (int i = 0; i < 60 && hi - lo > 1e-16 * (1.0 + std::abs(b)); ++i) {
        const double mid = 0.5 * (lo + hi);
        (h(mid) < hmax ? lo : hi) = mid;
      }
      lo = hi;
    }
    s.f_max += adaptive(lo, b, std::abs(laws::scalar_of(s.f_max)), 0);
    s.h_max = T(hb);
    // The elastic branch's floor: the largest loading tangent dF/ddelta met (the DEM's largest
    // secant in the limit of small steps), sampled where the loading resumes and at its end.
    if (lo > a) raise_floor(s, lo);
    raise_floor(s, b);
  }
  void raise_floor(typename L::template State<T>& s, double t) const {
    ++*evaluations;
    const double rho = g.rho(t);
    const double R = g.free_radius(t);  // the grown radius with volume-conserving particles
    const auto [slope, at_cap] = L::loading_slope(h(t) / R, rho, R, p);
    if (at_cap) *capped = true;
    const T tangent = slope * T(per);
    if (laws::scalar_of(tangent) > laws::scalar_of(s.k_floor)) s.k_floor = tangent;
  }
};

}  // namespace detail

// Runs the unit cell along `path` with `law` (the T-valued parameters of one law of the
// registry): incremental laws are integrated along the path, the others evaluated at each
// output point with their history.
// `cache` (optional) memoises the free radii of volume-conserving particles: pass the same one
// only with the same options and path.
template <class T>
UnitCellCurve<T> compact(const UnitCellOptions& opt, const StrainPath& path,
                         const LawModel<T>& law, FreeRadiusCache* cache = nullptr) {
  opt.validate();
  path.validate();
  const LatticeInfo& info = lattice_info(opt.lattice);
  const int nc = static_cast<int>(info.contacts.size());
  detail::CellGeometry g{&info,
                         opt.radius,
                         opt.volume_conserving,
                         opt.surface_fraction,
                         {Eigen::Vector3d::Zero(),
                          Eigen::Vector3d::Constant(info.edge_over_radius * opt.radius),
                          Eigen::Vector3d::Zero()}};
  g.cache = cache;
  UnitCellCurve<T> curve;
  curve.labels = info.labels;
  curve.volume_conserving = opt.volume_conserving;

  return laws::visit_law<T>(law, [&](auto law_row, const auto& params) {
    using L = decltype(law_row);
    using State = typename L::template State<T>;
    std::vector<State> state(nc);
    double per = 0.5;  // h/delta reported: delta/2 unless an incremental law says otherwise
    if constexpr (L::incremental) per = L::per_overlap(params);
    curve.h_per_overlap = per;
    auto record = [&](double t_local, double t_total) {
      UnitCellPoint<T> pt;
      pt.t = t_total;
      const Eigen::Vector3d edges = g.edges_at(t_local);
      pt.rho = g.rho_of(edges);
      const double R = g.free_radius(t_local);
      const T r_star = T(0.5 * R);
      pt.free_radius = R / opt.radius;
      const double volume = edges.prod() / info.basis;
      pt.force.resize(nc);
      pt.h_over_r.resize(nc);
      for (int k = 0; k < nc; ++k) {
        const Eigen::Vector3d l = edges.cwiseProduct(info.contacts[k]);
        const double len = l.norm();
        const double delta = 2.0 * R - len;
        T f;
        if constexpr (L::incremental) {
          f = L::path_force(state[k], delta, r_star, params);
        } else {
          const laws::ContactGeometry<T> geom{T(delta), r_star};
          f = L::evaluate(geom, T(pt.rho), params, state[k]).force;
        }
        pt.force[k] = f;
        pt.h_over_r[k] = per * delta / R;
        for (int i = 0; i < 3; ++i) pt.stress[i] += f * T(l[i] * l[i] / (len * volume));
      }
      curve.points.push_back(std::move(pt));
    };

    auto check_geometry = [&](double t_local) {
      const Eigen::Vector3d L_now = g.edges_at(t_local);
      const double R = g.free_radius(t_local);
      for (const auto& u : info.third_shell)
        if (L_now.cwiseProduct(u).norm() < 2.0 * R)
          throw SimulationError(
              "unit cell: on path '" + path.name + "' third-neighbour images of the " +
              std::string(info.name) + " lattice come into contact at rho = " +
              std::to_string(g.rho(t_local)) + "; only the first two neighbour shells are modelled");
      if (g.rho(t_local) >= 1.0)
        throw SimulationError("unit cell: path '" + path.name +
                              "' reaches rho >= 1 at t = " + std::to_string(t_local));
    };

    double t_total = 0.0;
    record(0.0, 0.0);
    for (const auto& seg : path.segments) {
      g.cell.strain_rate = seg.direction;
      // Contacts equal by symmetry in this segment (same geometry, same history) are
      // integrated once: 3x fewer evaluations for SC isostatic, 4x for BCC.
      std::vector<int> rep(nc);
      for (int k = 0; k < nc; ++k) {
        rep[k] = k;
        if constexpr (L::incremental)
          for (int q = 0; q < k && rep[k] == k; ++q)
            if (rep[q] == q && g.same_history_geometry(k, q) &&
                laws::scalar_of(state[k].h_max) == laws::scalar_of(state[q].h_max) &&
                laws::scalar_of(state[k].f_max) == laws::scalar_of(state[q].f_max))
              rep[k] = q;
      }
      for (int j = 1; j <= seg.points; ++j) {
        [[maybe_unused]] const double ta = seg.length * (j - 1) / seg.points;
        const double tb = seg.length * j / seg.points;
        check_geometry(tb);
        if constexpr (L::incremental) {
          for (int k = 0; k < nc; ++k) {
            if (rep[k] != k) {
              state[k] = state[rep[k]];
              continue;
            }
            detail::IncrementalIntegrator<L, T> integ{g,   params, opt, k, per, &curve.evaluations,
                                                      &curve.rho_capped};
            integ.advance(ta, tb, state[k]);
          }
        }
        record(tb, t_total + tb);
      }
      t_total += seg.length;
      g.cell.size = g.edges_at(seg.length);
      g.t_offset = t_total;
    }
    return curve;
  });
}
}  // namespace densa::unitcell
