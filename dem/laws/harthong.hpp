#pragma once
// Harthong et al. high-density incremental normal contact law.
//
// Harthong, Jerier, Doremus, Imbault, Donze, Powder Technol. (2009), "Modeling of high-density
// compaction of granular materials by the Discrete Element Method"; used in Jerier et al.,
// "Study of cold powder compaction by using the discrete element method" (eqs. 6-8), with the
// corrections of docs/physics.md:
//
//   F(t + dt) = F(t) + 2 sigma0 R S dh
//   S = a1 exp(b1 h/R) + a2 exp(-b2 h/R) + a3 [max(0, rho - rho0)]^p / (1 - rho)
//   p = 2 (published; a refit may free it, see HarthongCoeffs::p),
//   a1 = 0.97 - 0.58/m,  a2 = 15/(1 + 3/m) - 4,  a3 = 15 (1 - 1/(2m)),
//   b1 = 1.75 (1 + 1/(2m)),  b2 = 8.
//
// * R = 2 R* (the particle radius for equal spheres; the paper's polydisperse rule).
// * h is the indentation of the FE unit cell where the law was identified: h = delta/2 for a
//   pair (default, HConvention::half_overlap), i.e. the wall overlap itself for a wall contact
//   under the mirror rule. HConvention::full_overlap (h = delta) is kept as a named option.
// * rho = (rho_i + rho_j)/2 from the weighted Voronoi cells (rho_i for a wall contact); rho0 is
//   a parameter, default 0.52 (docs/physics.md: one value for the cell's start and the law's
//   reference).
// * Guard as rho -> 1: rho is capped at rho_cap (default 0.999) inside S, so S stays finite
//   (S <= a3 (rho_cap - rho0)^2 / (1 - rho_cap)); the output flags `rho_capped` so the caller
//   can stop or report. Loading beyond the cap is not physical for an incompressible solid.
// * Unloading (the published law is loading-only; choice documented here and in
//   docs/physics.md): below the largest indentation h_max the force follows a linear elastic
//   branch through the last loading point (delta_max, F_max),
//     F = max(0, F_max - k_u (delta_max - delta)),
//     k_u = max(2 E* a_max, k_floor),  a_max = sqrt(2 R* delta_max),
//     k_floor = the largest loading secant so far, max over the increments of
//               (F_new - F_old) / (delta_new - delta_old) = 2 sigma0 R S_mid dh/ddelta.
//   2 E* a_max is Sneddon's contact stiffness with the geometric contact radius of the
//   truncated spheres. The floor is needed because S grows like 1/(1 - rho): where the loading
//   secant exceeds k_u, a load by e beyond delta_max and back ends above F_max's line, and the
//   cycle returns 0.5 (secant - k_u) e^2 more work than it absorbed (bench/logs/
//   dense-2026-12-16.txt: copper die runs blew up from it). With k_u >= every secant so far,
//   and k_u never decreasing along the history (both terms only grow), every
//   load-unload-reload cycle absorbs work >= 0, exactly in the increments the DEM takes. The
//   floor binds above rho ~0.983 (copper) / ~0.994 (lead) at h/R = 0.2, and near zero overlap,
//   where Sneddon's stiffness vanishes. The force never goes negative; reloading returns along
//   the same line to (h_max, F_max) and continues on the incremental loading curve.
// * Critical stiffness (the stable time step): the largest tangent the next step can see, the
//   unloading stiffness and the loading tangent (at h on the loading branch, at h_max and the
//   present rho on the elastic branch, from where the next step may load again).
// Units: SI. delta total overlap [m], R* [m], sigma0 and E* [Pa], F [N].
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "dem/laws/contact_geometry.hpp"
#include "dem/laws/law.hpp"
#include "dem/laws/scalar.hpp"

namespace densa::laws {

enum class HConvention {
  half_overlap,  // h = delta/2: the FE cell face's indentation (default, physics.md)
  full_overlap,  // h = delta
};

inline constexpr double kDefaultRho0 = 0.52;
inline constexpr double kDefaultRhoCap = 0.999;

// The ten constants of the m-formulas, in the order they appear above:
// a1 = k0 - k1/m, a2 = k2/(1 + k3/m) - k4, a3 = k5 (1 - k6/m), b1 = k7 (1 + k8/m), b2 = k9.
template <class T>
struct MFormula {
  std::array<T, 10> k{T(0.97), T(0.58), T(15.0), T(3.0), T(4.0),
                      T(15.0), T(0.5),  T(1.75), T(0.5), T(8.0)};
};

template <class T>
struct HarthongCoeffs {
  T a1, a2, a3, b1, b2;
  T rho0{kDefaultRho0};
  // Exponent of the density excess: 2 in the published law; the volume-conserving refit frees
  // it (docs/physics.md: the data ask for a gentler rise from rho0).
  T p{2.0};

  // The published coefficients for hardening exponent m (or those of another m-formula).
  static HarthongCoeffs from_m(const T& m, const MFormula<T>& f = {}, const T& rho0 = T(kDefaultRho0)) {
    const auto& k = f.k;
    return {k[0] - k[1] / m,
            k[2] / (T(1.0) + k[3] / m) - k[4],
            k[5] * (T(1.0) - k[6] / m),
            k[7] * (T(1.0) + k[8] / m),
            k[9],
            rho0};
  }
};

template <class T>
struct HarthongParams {
  HarthongCoeffs<T> coeffs;
  T sigma0;  // hardening stress [Pa]
  T e_star;  // effective modulus for the elastic unloading branch [Pa]
  HConvention h_convention = HConvention::half_overlap;
  double rho_cap = kDefaultRhoCap;
};

template <class T>
struct HarthongState {
  T h_max{0.0};  // largest indentation reached [m]
  T f_max{0.0};  // loading-curve force at h_max [N]
  T k_floor{0.0};  // largest loading secant dF/ddelta so far [N/m]: the unloading floor
};

template <class T>
struct HarthongOutput : LawOutput<T> {
  HarthongState<T> state;
};

// h from the total overlap, and dh/ddelta.
template <class T>
T indentation(const T& delta, HConvention c) {
  return c == HConvention::half_overlap ? T(0.5) * delta : delta;
}
inline double indentation_per_overlap(HConvention c) {
  return c == HConvention::half_overlap ? 0.5 : 1.0;
}

// Dimensionless stiffness S(h/R, rho), rho capped at rho_cap.
template <class T>
T harthong_s(const HarthongCoeffs<T>& c, const T& h_over_r, const T& rho,
             double rho_cap = kDefaultRhoCap) {
  using std::exp;
  T r = rho;
  if (scalar_of(r) > rho_cap) r = T(rho_cap);
  T s = c.a1 * exp(c.b1 * h_over_r) + c.a2 * exp(-c.b2 * h_over_r);
  const T excess = r - c.rho0;
  if (scalar_of(excess) > 0.0) {
    using std::pow;
    // The published square exactly (bit for bit) unless the exponent is another or fitted.
    // (the same order of operations as before p existed: the rounding is part of the result)
    if (scalar_of(c.p) == 2.0 && is_constant(c.p))
      s += c.a3 * excess * excess / (T(1.0) - r);
    else
      s += c.a3 * T(pow(excess, c.p)) / (T(1.0) - r);
  }
  return s;
}

// Elastic unloading stiffness k_u = dF/ddelta below the largest overlap delta_max.
template <class T>
T harthong_unloading_stiffness(const T& delta_max, const T& r_star, const T& e_star) {
  using std::sqrt;
  if (!(scalar_of(delta_max) > 0.0)) return T(0.0);
  return T(2.0) * e_star * sqrt(T(2.0) * r_star * delta_max);
}

// Stiffness of the elastic branch of state `s`: Sneddon's at delta_max, floored by the
// largest loading secant of the history.
template <class T>
T harthong_elastic_stiffness(const HarthongState<T>& s, const T& r_star, const HarthongParams<T>& p) {
  const T per = T(indentation_per_overlap(p.h_convention));
  const T sneddon = harthong_unloading_stiffness(s.h_max / per, r_star, p.e_star);
  return scalar_of(s.k_floor) > scalar_of(sneddon) ? s.k_floor : sneddon;
}

// Force on the elastic branch of state `s` at overlap delta (below the largest overlap).
template <class T>
T harthong_elastic_force(const HarthongState<T>& s, const T& delta, const T& r_star,
                         const HarthongParams<T>& p) {
  const T per = T(indentation_per_overlap(p.h_convention));
  const T delta_max = s.h_max / per;
  const T f = s.f_max - harthong_elastic_stiffness(s, r_star, p) * (delta_max - delta);
  return scalar_of(f) > 0.0 ? f : T(0.0);
}

// One incremental step to overlap `delta` at contact solid fraction `rho` from `state`.
// Loading increments use S at the midpoint of [h_max, h] (second order in the step).
template <class T>
HarthongOutput<T> harthong(const T& delta, const T& r_star, const T& rho,
                           const HarthongParams<T>& p, HarthongState<T> state) {
  HarthongOutput<T> out{{T(0.0), T(0.0), T(0.0), false}, state};
  const T radius = T(2.0) * r_star;
  const T h = indentation(delta, p.h_convention);
  const T per = T(indentation_per_overlap(p.h_convention));
  if (scalar_of(h) > scalar_of(state.h_max)) {
    const T h0 = scalar_of(state.h_max) > 0.0 ? state.h_max : T(0.0);
    const T dh = h - h0;
    const T s_mid = harthong_s(p.coeffs, (h0 + T(0.5) * dh) / radius, rho, p.rho_cap);
    out.state.f_max = state.f_max + T(2.0) * p.sigma0 * radius * s_mid * dh;
    const T secant = T(2.0) * p.sigma0 * radius * s_mid * per;  // (F - F_max)/(delta - delta_max)
    out.state.h_max = h;
    if (scalar_of(secant) > scalar_of(state.k_floor)) out.state.k_floor = secant;
    out.force = out.state.f_max;
    out.stiffness =
        T(2.0) * p.sigma0 * radius * harthong_s(p.coeffs, h / radius, rho, p.rho_cap) * per;
    const T elastic = harthong_elastic_stiffness(out.state, r_star, p);
    out.critical_stiffness = scalar_of(elastic) > scalar_of(out.stiffness) ? elastic : out.stiffness;
  } else {
    const T elastic = harthong_elastic_stiffness(state, r_star, p);
    out.force = harthong_elastic_force(state, delta, r_star, p);
    out.stiffness = scalar_of(out.force) > 0.0 ? elastic : T(0.0);
    out.critical_stiffness = elastic;
    // From here the next step may load again, past h_max at this rho. Not for a contact that
    // is apart (delta <= 0): it carries no stiffness, and the step that closes it reports its own.
    if (scalar_of(delta) > 0.0) {
      const T loading =
          T(2.0) * p.sigma0 * radius * harthong_s(p.coeffs, state.h_max / radius, rho, p.rho_cap) * per;
      if (scalar_of(loading) > scalar_of(elastic)) out.critical_stiffness = loading;
    }
  }
  out.rho_capped = scalar_of(rho) >= p.rho_cap;
  return out;
}

// Where S is smallest over the law's domain 0 <= h/R <= 1, 0 <= rho <= rho_cap (h <= R: beyond
// it the centres would cross): a negative S makes the loading force attractive, so such
// coefficients are refused (LawOptions, fit). The density term is >= 0 for a3 >= 0 (smallest
// at rho <= rho0) and most negative at rho_cap otherwise; a1 e^(b1 x) + a2 e^(-b2 x) is smallest
// at an end of [0, 1] or where its derivative vanishes, e^((b1 + b2) x) = a2 b2 / (a1 b1).
struct SMinimum {
  double s, h_over_r, rho;
};
inline SMinimum harthong_s_minimum(const HarthongCoeffs<double>& c, double rho_cap) {
  const double rho = c.a3 >= 0.0 ? std::min(c.rho0, rho_cap) : rho_cap;
  auto at = [&](double x) { return SMinimum{harthong_s(c, x, rho, rho_cap), x, rho}; };
  SMinimum best = at(0.0);
  const SMinimum end = at(1.0);
  if (end.s < best.s) best = end;
  const double ratio = c.a1 * c.b1 != 0.0 ? c.a2 * c.b2 / (c.a1 * c.b1) : 0.0;
  if (ratio > 0.0 && c.b1 + c.b2 > 0.0) {
    const double x = std::log(ratio) / (c.b1 + c.b2);
    if (x > 0.0 && x < 1.0) {
      const SMinimum mid = at(x);
      if (mid.s < best.s) best = mid;
    }
  }
  return best;
}

// The geometric contact radius a = sqrt(2 R* delta) of the truncated spheres (0 out of
// contact): the one the elastic unloading uses, and the one friction acts on (the law itself
// gives no contact area).
template <class T>
T harthong_contact_radius(const T& delta, const T& r_star) {
  using std::sqrt;
  return scalar_of(delta) > 0.0 ? T(sqrt(T(2.0) * r_star * delta)) : T(0.0);
}

// The registry's row (law.hpp lists what a row provides). Incremental: the unit cell
// integrates loading_slope() along its path instead of stepping evaluate().
struct Harthong {
  static constexpr const char* name = "harthong";
  static constexpr const char* summary =
      "Harthong et al. 2009 high-density incremental law (Voronoi local solid fraction)";
  static constexpr bool reads_rho = true;
  static constexpr bool incremental = true;
  template <class T>
  using Params = HarthongParams<T>;
  template <class T>
  using State = HarthongState<T>;

  template <class T, class Inputs>
  static Params<T> mix(const Inputs& in) {
    return {in.coeffs, T(in.sigma0), T(in.e_star), in.h_convention, in.rho_cap};
  }
  template <class T>
  static LawOutput<T> evaluate(const ContactGeometry<T>& g, const T& rho, const Params<T>& p,
                               State<T>& state) {
    auto o = harthong(g.delta, g.r_star, rho, p, state);
    state = o.state;
    return o;
  }
  static double rho_threshold(const Params<double>& p) { return p.coeffs.rho0; }
  template <class T>
  static T contact_radius(const ContactGeometry<T>& g, const Params<T>&, const State<T>&) {
    return harthong_contact_radius(g.delta, g.r_star);
  }

  // dh/ddelta, and dF/dh = 2 sigma0 R S(h/R, rho) on the loading curve (R = 2 R*), with
  // whether rho reached the cap.
  template <class T>
  static double per_overlap(const Params<T>& p) {
    return indentation_per_overlap(p.h_convention);
  }
  template <class T>
  static std::pair<T, bool> loading_slope(double h_over_r, double rho, double radius,
                                          const Params<T>& p) {
    return {T(2.0 * radius) * p.sigma0 * harthong_s(p.coeffs, T(h_over_r), T(rho), p.rho_cap),
            rho >= p.rho_cap};
  }
  // Force at overlap delta of a contact whose loading history is `state`.
  template <class T>
  static T path_force(const State<T>& s, double delta, const T& r_star, const Params<T>& p) {
    return per_overlap(p) * delta >= scalar_of(s.h_max) && delta > 0.0
               ? s.f_max
               : harthong_elastic_force(s, T(delta), r_star, p);
  }

  static Description describe(const Params<double>& p, int digits) {
    const auto& c = p.coeffs;
    return {{"coefficients", "a1=" + number(c.a1, digits) + " a2=" + number(c.a2, digits) +
                                 " a3=" + number(c.a3, digits) + " b1=" + number(c.b1, digits) +
                                 " b2=" + number(c.b2, digits) + " rho0=" + number(c.rho0, digits) +
                                 (c.p != 2.0 ? " p=" + number(c.p, digits) : std::string())},
            {"h_convention", p.h_convention == HConvention::half_overlap ? "delta/2" : "delta"},
            {"rho0", number(c.rho0, digits)},
            {"rho_cap", number(p.rho_cap, digits)},
            {"sigma0_Pa", number(p.sigma0, digits)},
            {"e_star_Pa", number(p.e_star, digits)},
            {"unloading", "linear elastic through (delta_max, F_max), k = max(2 E* sqrt(2 R* delta_max), "
                          "largest loading secant)"}};
  }
};

}  // namespace densa::laws
