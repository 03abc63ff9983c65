#pragma once
// Hertz elastic normal contact.
//
//   F = 4/3 E* sqrt(R*) delta^(3/2),      dF/ddelta = 2 E* sqrt(R* delta) = 2 E* a
//   1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j,   a = sqrt(R* delta) (contact radius)
//
// delta is the total overlap [m], R* the reduced radius [m], E* [Pa]; F [N], compression > 0.
// Valid for small elastic strains (a << R*). Reversible: no contact state.
// Reference: H. Hertz, J. reine angew. Math. 92 (1882) 156; K.L. Johnson, Contact Mechanics
// (1985), ch. 4.
#include "dem/laws/contact_geometry.hpp"
#include "dem/laws/law.hpp"
#include "dem/laws/scalar.hpp"

namespace densa::laws {

template <class T>
struct HertzParams {
  T e_star;  // effective modulus E* [Pa]
};

inline double effective_modulus(double e_i, double nu_i, double e_j, double nu_j) {
  return 1.0 / ((1.0 - nu_i * nu_i) / e_i + (1.0 - nu_j * nu_j) / e_j);
}

template <class T>
LawOutput<T> hertz(const T& delta, const T& r_star, const HertzParams<T>& p) {
  using std::sqrt;
  if (!(scalar_of(delta) > 0.0)) return {T(0.0), T(0.0), T(0.0), false};
  const T a = sqrt(r_star * delta);
  const T k = T(2.0) * p.e_star * a;
  return {T(4.0 / 3.0) * p.e_star * a * delta, k, k, false};
}

// Hertz's contact radius a = sqrt(R* delta) (0 out of contact): the area friction acts on.
template <class T>
T hertz_contact_radius(const T& delta, const T& r_star) {
  using std::sqrt;
  return scalar_of(delta) > 0.0 ? T(sqrt(r_star * delta)) : T(0.0);
}

// The registry's row (law.hpp lists what a row provides).
struct Hertz : ReversibleLaw<Hertz> {
  static constexpr const char* name = "hertz";
  static constexpr const char* summary = "Hertz elastic contact";
  template <class T>
  using Params = HertzParams<T>;

  template <class T, class Inputs>
  static Params<T> mix(const Inputs& in) {
    return {T(in.e_star)};
  }
  template <class T>
  static LawOutput<T> force(const T& delta, const T& r_star, const Params<T>& p) {
    return hertz(delta, r_star, p);
  }
  template <class T>
  static T contact_radius(const ContactGeometry<T>& g, const Params<T>&, const NoState<T>&) {
    return hertz_contact_radius(g.delta, g.r_star);
  }
  static Description describe(const Params<double>& p, int digits) {
    return {{"e_star_Pa", number(p.e_star, digits)}};
  }
};

}  // namespace densa::laws
