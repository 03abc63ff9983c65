#pragma once
// Storåkers rigid-plastic power-law-hardening normal contact, with elastic unloading.
//
// Hardening sigma = sigma0 eps^(1/m). Loading (Storåkers, Biwa & Larsson, Int. J. Solids Struct.
// 34 (1997) 3061; corrected exponents in docs/physics.md):
//   F = K(m) sigma0 R*^(1 - 1/(2m)) delta^(1 + 1/(2m)),
//   K(m) = pi 2^(1 - 3/(2m)) 3^(1 - 1/m) c^(2 + 1/m),   c^2 = 1.43 exp(-0.97/m),
//   contact area A = 2 pi c^2 R* delta, so a^2 = 2 c^2 R* delta.
// The exponents of R* and delta sum to 2: F scales as sigma0 * length^2. As m -> infinity the
// mean pressure F/A -> 3 sigma0 (Tabor). K(4.17) = 12.9845 (lead), K(3.33) = 10.7049 (copper).
//
// Unloading (choice documented here): Hertzian elastic recovery of the contact left at the
// largest overlap delta_max (Mesarovic & Johnson, J. Mech. Phys. Solids 48 (2000) 2009):
//   delta_e = 3 F_max / (4 E* a_max)   (elastic recovery, capped at delta_max),
//   delta_p = delta_max - delta_e      (plastic overlap, kept),
//   F = F_max ((delta - delta_p)/delta_e)^(3/2) for delta_p < delta < delta_max, 0 below delta_p.
// Its initial slope is 2 E* a_max (Sneddon's elastic contact stiffness). Reloading follows the
// same elastic branch back to delta_max and then the loading curve.
// Valid while contacts are independent: relative density up to about 0.8-0.85.
// Units: SI; delta total overlap [m], R* [m], sigma0 and E* [Pa], F [N].
#include "dem/laws/contact_geometry.hpp"
#include "dem/laws/law.hpp"
#include "dem/laws/scalar.hpp"

namespace densa::laws {

template <class T>
struct StorakersParams {
  T sigma0;  // hardening stress [Pa]
  T m;       // hardening exponent (sigma = sigma0 eps^(1/m)), m >= 1
  T e_star;  // effective modulus for the elastic unloading branch [Pa]
  // K(m) and c^2(m), cached by with_cache() so the hot loop does not recompute their powers;
  // zero means "compute on the fly".
  T prefactor{0.0};
  T c2{0.0};
};

template <class T>
struct StorakersState {
  T delta_max{0.0};  // largest total overlap reached [m]
};

template <class T>
struct StorakersOutput : LawOutput<T> {
  StorakersState<T> state;
};

// c^2(m) = 1.43 exp(-0.97/m)
template <class T>
T storakers_c2(const T& m) {
  using std::exp;
  return T(1.43) * exp(T(-0.97) / m);
}

// K(m) such that F = K sigma0 R*^(1-1/(2m)) delta^(1+1/(2m)).
template <class T>
T storakers_prefactor(const T& m) {
  using std::pow;
  const T inv_m = T(1.0) / m;
  return T(kPi) * pow(T(2.0), T(1.0) - T(1.5) * inv_m) * pow(T(3.0), T(1.0) - inv_m) *
         pow(storakers_c2(m), T(1.0) + T(0.5) * inv_m);
}

// The parameters with K(m) and c^2(m) filled in.
template <class T>
StorakersParams<T> with_cache(StorakersParams<T> p) {
  p.prefactor = storakers_prefactor(p.m);
  p.c2 = storakers_c2(p.m);
  return p;
}

template <class T>
T cached_prefactor(const StorakersParams<T>& p) {
  return scalar_of(p.prefactor) > 0.0 ? p.prefactor : storakers_prefactor(p.m);
}
template <class T>
T cached_c2(const StorakersParams<T>& p) {
  return scalar_of(p.c2) > 0.0 ? p.c2 : storakers_c2(p.m);
}

// F = K sigma0 R*^(1 - 1/(2m)) delta^(1 + 1/(2m)) with K given.
template <class T>
T storakers_force_k(const T& delta, const T& r_star, const StorakersParams<T>& p, const T& k) {
  using std::pow;
  if (!(scalar_of(delta) > 0.0)) return T(0.0);
  const T half_inv_m = T(0.5) / p.m;
  return k * p.sigma0 * pow(r_star, T(1.0) - half_inv_m) * pow(delta, T(1.0) + half_inv_m);
}

// Loading-curve force F(delta); zero for delta <= 0.
template <class T>
T storakers_loading_force(const T& delta, const T& r_star, const T& sigma0, const T& m) {
  using std::pow;
  if (!(scalar_of(delta) > 0.0)) return T(0.0);
  const T half_inv_m = T(0.5) / m;
  return storakers_prefactor(m) * sigma0 * pow(r_star, T(1.0) - half_inv_m) *
         pow(delta, T(1.0) + half_inv_m);
}

// The elastic branch left by loading to delta_max: its peak force and elastic recovery.
template <class T>
struct StorakersUnloading {
  T f_max;    // force at delta_max [N]
  T delta_e;  // elastic recovery [m], <= delta_max; delta_p = delta_max - delta_e
};

template <class T>
StorakersUnloading<T> storakers_unloading(const T& delta_max, const T& r_star,
                                          const StorakersParams<T>& p) {
  using std::sqrt;
  const T f_max = storakers_force_k(delta_max, r_star, p, cached_prefactor(p));
  const T a_max = sqrt(T(2.0) * cached_c2(p) * r_star * delta_max);
  T delta_e = T(3.0) * f_max / (T(4.0) * p.e_star * a_max);
  if (scalar_of(delta_e) > scalar_of(delta_max)) delta_e = delta_max;
  return {f_max, delta_e};
}

// Plastic overlap left after full unloading from delta_max.
template <class T>
T storakers_plastic_overlap(const T& delta_max, const T& r_star, const StorakersParams<T>& p) {
  if (!(scalar_of(delta_max) > 0.0)) return T(0.0);
  return delta_max - storakers_unloading(delta_max, r_star, p).delta_e;
}

// One evaluation at overlap `delta` from contact state `state`; returns force, stiffness and the
// new state.
template <class T>
StorakersOutput<T> storakers(const T& delta, const T& r_star, const StorakersParams<T>& p,
                             StorakersState<T> state) {
  using std::sqrt;
  StorakersOutput<T> out{{T(0.0), T(0.0), T(0.0), false}, state};
  if (scalar_of(delta) >= scalar_of(state.delta_max)) {  // on the loading curve
    out.state.delta_max = delta;
    if (!(scalar_of(delta) > 0.0)) return out;
    out.force = storakers_force_k(delta, r_star, p, cached_prefactor(p));
    out.stiffness = (T(1.0) + T(0.5) / p.m) * out.force / delta;
    const T elastic = T(2.0) * p.e_star * sqrt(T(2.0) * cached_c2(p) * r_star * delta);
    out.critical_stiffness = scalar_of(elastic) > scalar_of(out.stiffness) ? elastic : out.stiffness;
    return out;
  }
  // Elastic unloading / reloading branch below delta_max.
  const auto branch = storakers_unloading(state.delta_max, r_star, p);
  const T x = (delta - (state.delta_max - branch.delta_e)) / branch.delta_e;
  out.critical_stiffness = T(1.5) * branch.f_max / branch.delta_e;  // slope at delta_max
  if (!(scalar_of(x) > 0.0)) return out;
  const T sx = sqrt(x);
  out.force = branch.f_max * x * sx;
  out.stiffness = out.critical_stiffness * sx;
  return out;
}

// Storåkers' contact radius a = sqrt(2 c^2 R* delta) at total overlap delta (0 out of
// contact): the area A = pi a^2 the mean pressure acts on, and the one friction acts on.
template <class T>
T storakers_contact_radius(const T& delta, const T& r_star, const StorakersParams<T>& p) {
  using std::sqrt;
  return scalar_of(delta) > 0.0 ? T(sqrt(T(2.0) * cached_c2(p) * r_star * delta)) : T(0.0);
}

// The registry's row (law.hpp lists what a row provides).
struct Storakers {
  static constexpr const char* name = "storakers";
  static constexpr const char* summary =
      "Storakers rigid-plastic power-law hardening, elastic unloading";
  static constexpr bool reads_rho = false;
  static constexpr bool incremental = false;
  template <class T>
  using Params = StorakersParams<T>;
  template <class T>
  using State = StorakersState<T>;

  template <class T, class Inputs>
  static Params<T> mix(const Inputs& in) {
    return with_cache(StorakersParams<T>{T(in.sigma0), T(in.m), T(in.e_star)});
  }
  template <class T>
  static LawOutput<T> evaluate(const ContactGeometry<T>& g, const T& /*rho*/, const Params<T>& p,
                               State<T>& state) {
    const auto o = storakers(g.delta, g.r_star, p, state);
    state = o.state;
    return o;
  }
  static double rho_threshold(const Params<double>&) { return 0.0; }
  template <class T>
  static T contact_radius(const ContactGeometry<T>& g, const Params<T>& p, const State<T>&) {
    return storakers_contact_radius(g.delta, g.r_star, p);
  }
  static Description describe(const Params<double>& p, int digits) {
    return {{"coefficients", "K(m)=" + number(cached_prefactor(p), digits)},
            {"sigma0_Pa", number(p.sigma0, digits)},
            {"m_law", number(p.m, digits)},
            {"e_star_Pa", number(p.e_star, digits)},
            {"unloading", "Hertzian elastic (Mesarovic & Johnson 2000)"}};
  }
};

}  // namespace densa::laws
