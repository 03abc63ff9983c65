#pragma once
// Linear (Hookean) normal spring: the simplest reference law, and the check that a law is one
// header, one row in registry.hpp and one test.
//
//   F = k delta,  k = E* R* (default) or k = kn   (delta the total overlap [m], R* the
//   reduced radius [m])
//
// k = E* R* makes the spring scale with the pair like Hertz's contact stiffness 2 E* a does;
// `--law-param kn=...` [N/m] sets one stiffness for every contact, as LAMMPS granular `hooke`
// takes k_n. Reversible, no state, frictionless. Valid only for small overlaps: as a model of a
// real contact it has neither Hertz's delta^(3/2) nor plasticity.
// Reference: e.g. Cundall & Strack, Geotechnique 29 (1979) 47 (the linear spring of early DEM).
#include <array>
#include <cmath>

#include "dem/laws/contact_geometry.hpp"
#include "dem/laws/law.hpp"
#include "dem/laws/scalar.hpp"

namespace densa::laws {

template <class T>
struct HookeParams {
  T e_star;    // effective modulus E* [Pa]; k = E* R*
  T kn{0.0};   // > 0: this stiffness for every contact instead [N/m]
};

template <class T>
LawOutput<T> hooke(const T& delta, const T& r_star, const HookeParams<T>& p) {
  if (!(scalar_of(delta) > 0.0)) return {T(0.0), T(0.0), T(0.0), false};
  const T k = scalar_of(p.kn) > 0.0 ? p.kn : p.e_star * r_star;
  return {k * delta, k, k, false};
}

struct Hooke : ReversibleLaw<Hooke> {
  static constexpr const char* name = "hooke";
  static constexpr const char* summary = "linear spring F = E* R* delta (reference law)";
  template <class T>
  using Params = HookeParams<T>;
  static constexpr std::array<ParameterSpec, 1> parameters{
      {{"kn", 0.0, 0.0, 1e12, "N/m", "one normal stiffness for every contact (0: E* R*)"}}};

  template <class T, class Inputs>
  static Params<T> mix(const Inputs& in) {
    return {T(in.e_star), T(in.parameter(parameters[0]))};
  }
  template <class T>
  static LawOutput<T> force(const T& delta, const T& r_star, const Params<T>& p) {
    return hooke(delta, r_star, p);
  }
  // The spring has no contact area of its own: friction acts on Hertz's a = sqrt(R* delta),
  // the area of the spheres it stands for.
  template <class T>
  static T contact_radius(const ContactGeometry<T>& g, const Params<T>&, const NoState<T>&) {
    using std::sqrt;
    return scalar_of(g.delta) > 0.0 ? T(sqrt(g.r_star * g.delta)) : T(0.0);
  }
  static Description describe(const Params<double>& p, int digits) {
    return {{"e_star_Pa", number(p.e_star, digits)},
            {"stiffness", p.kn > 0.0 ? "k = kn" : "k = E* R*"}};
  }
};

}  // namespace densa::laws
