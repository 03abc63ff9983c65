#pragma once
// What every normal contact law shares: its output, its per-contact state slot and its
// description. A law itself is one traits struct in its own header (hertz.hpp, ...), listed
// once in registry.hpp; the engine, the unit cell and the fit reach it only through them.
//
// A law's traits struct has (checked by `NormalLaw` in registry.hpp, so a missing one does not
// compile):
//   name, summary                 CLI/file spelling and one line for --help
//   reads_rho                     needs the Voronoi local solid fraction (else never computed)
//   incremental                   force integrated along the loading path (dF = k dh) rather
//                                 than a function of the overlap and the state; such a law
//                                 also gives loading_slope() and path_force() (unitcell/)
//   Params<T>, State<T>           parameters (templated on the scalar for the fit's Jets) and
//                                 per-contact history (trivially copyable, fits a StateSlot)
//   mix<T>(inputs)                material + law options -> Params<T> (the one mixing path)
//   evaluate(g, rho, p, state)    force, tangent and critical stiffness; updates the state
//   rho_threshold(p)              below it the law ignores rho (0: reads it everywhere)
//   describe(p, digits)           every parameter, for provenance and the checkpoint key
//   contact_radius(g, p, state)   the law's contact radius a: the area the tangential spring
//                                 (tangential.hpp, k_t = 8 G* a) acts on in frictional runs
//   parameters (optional)         numbers of the law's own a user may set (--law-param
//                                 name=value): name, default, allowed range, unit; mix reads
//                                 them from LawInputs::parameter(), and they join the
//                                 provenance and the checkpoint key by themselves
// A reversible law without history that ignores rho derives the defaults from ReversibleLaw
// and gives only its kernel, force(delta, r_star, p).
#include <array>
#include <cstdio>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dem/laws/contact_geometry.hpp"

namespace densa::laws {

// What every normal law returns.
template <class T>
struct LawOutput {
  T force;               // normal force [N], >= 0 (compression positive)
  T stiffness;           // tangent dF/ddelta [N/m] of the current branch, w.r.t. total overlap
  T critical_stiffness;  // largest tangent the next step may see (loading or elastic
                         // unloading): what the stable time step must use
  bool rho_capped = false;  // the law read rho at its cap (rho_cap) in this evaluation
};

// A number of a law's own (law.hpp's `parameters` trait).
struct ParameterSpec {
  const char* name;
  double default_value;
  double min, max;  // allowed closed range
  const char* unit;
  const char* help;
};

// Per-contact history as the engine stores it: a few doubles, whatever the law. A law's
// State<double> is copied in and out (trivially copyable, checked at compile time).
using StateSlot = std::array<double, 4>;

// A law without history.
template <class T>
struct NoState {};

// The traits a reversible law without history that ignores rho shares (Hertz, Hooke): its row
// derives from ReversibleLaw<Row> and gives name, summary, Params, mix, describe and
// force(delta, r_star, params), the kernel.
template <class Row>
struct ReversibleLaw {
  static constexpr bool reads_rho = false;
  static constexpr bool incremental = false;
  // Force and stiffness are 0 at delta <= 0 (tests/laws check it for every such law): the
  // engine skips the law for contacts that are apart.
  static constexpr bool free_when_open = true;
  template <class T>
  using State = NoState<T>;
  template <class T, class P>
  static LawOutput<T> evaluate(const ContactGeometry<T>& g, const T& /*rho*/, const P& p,
                               NoState<T>& /*state*/) {
    return Row::force(g.delta, g.r_star, p);
  }
  template <class P>
  static double rho_threshold(const P&) {
    return 0.0;
  }
};

// A law that says so (free_when_open) gives no force, no stiffness and no state change at
// delta <= 0; others are always evaluated.
template <class L>
constexpr bool free_when_open() {
  if constexpr (requires { L::free_when_open; })
    return L::free_when_open;
  else
    return false;
}

// Name/value lines: provenance of every output file and the checkpoint key.
using Description = std::vector<std::pair<std::string, std::string>>;

// A number with `digits` significant digits (8 for provenance, 17 for the checkpoint key).
inline std::string number(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace densa::laws
