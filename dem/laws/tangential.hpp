#pragma once
// Tangential contact with history: a Mindlin-type linear elastic spring with Coulomb sliding,
// integrated incrementally (issue #13). The engine runs it for each wall contact as it comes
// and across the pair contacts in SIMD lanes (dem/engine/tangential_lanes.cpp).
//
//   k_t = 8 G* a,   1/G* = 2 (2 - nu_i)(1 + nu_i)/E_i + 2 (2 - nu_j)(1 + nu_j)/E_j
//   each step:  xi <- rotate(xi, n)  (into the current contact plane, length kept)
//               xi <- xi + (du - (du.n) n)      (tangential relative displacement increment)
//               F_t = -k_t xi
//               if |F_t| > mu F_n:  xi <- xi mu F_n / (k_t |xi|)   (slide to the Coulomb cone)
//                                   W += mu F_n |slip|,  |slip| = |xi_trial| - mu F_n / k_t
//
// k_t is the initial tangential stiffness of Mindlin (J. Appl. Mech. 16 (1949) 259), the
// linear-spring limit of Mindlin & Deresiewicz (J. Appl. Mech. 20 (1953) 327) with the
// partial-slip annulus ignored: full stick until the Coulomb limit, then full slip. Johnson,
// Contact Mechanics (1985), eq. 7.43 gives the compliance 1/(8 G* a) at Q = 0.
//
// a is the contact radius of the *normal law in use*, passed in by the caller: the tangential
// traction acts on that law's contact area, so each law supplies its own a (its row's
// `contact_radius` trait in registry.hpp, a helper in the law's header):
//   Hertz      a = sqrt(R* delta)                          (hertz.hpp: dF/ddelta = 2 E* a)
//   Storåkers  a = sqrt(2 c^2 R* delta), c^2 = 1.43 exp(-0.97/m) (storakers.hpp: A = pi a^2)
//   Harthong   a = sqrt(2 R* delta), the geometric radius of the truncated spheres (the one
//              its elastic unloading uses; the law itself gives no contact area)
// All at the current overlap delta; on the elastic unloading branches of the two plastic laws
// the real contact radius differs from it (docs/physics.md, "Tangential contact").
//
// Rotation rule (the history rotation of LAMMPS `pair_style granular`, Luding, Granular Matter
// 10 (2008) 235, eq. 17): remove the component of xi along the new normal n, then rescale to the
// old length. The rescale keeps the stored elastic energy 0.5 k_t |xi|^2 through a rigid
// rotation of the contact; plain projection would shorten xi by cos(theta) every step.
//
// Sign convention: du is the displacement of body i relative to body j at the contact point,
// n the unit normal; F_t is the force on i (on j: -F_t). Units: SI; xi and du [m], F [N], G* [Pa].
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dem/laws/law.hpp"
#include "dem/laws/scalar.hpp"

namespace densa::laws {

template <class T>
using Vec3 = std::array<T, 3>;

// Materials -> G*, Mindlin's effective shear modulus (G = E / (2 (1 + nu))).
inline double effective_shear_modulus(double e_i, double nu_i, double e_j, double nu_j) {
  return 1.0 / (2.0 * (2.0 - nu_i) * (1.0 + nu_i) / e_i + 2.0 * (2.0 - nu_j) * (1.0 + nu_j) / e_j);
}

template <class T>
struct TangentialParams {
  T mu;      // Coulomb friction coefficient, >= 0
  T g_star;  // effective shear modulus G* [Pa], > 0

  void validate() const {
    auto bad = [](const char* field, double v, const char* range) {
      throw std::invalid_argument(std::string("tangential contact: ") + field + " = " +
                                  number(v, 8) + " is outside the allowed range " + range);
    };
    if (!(std::isfinite(scalar_of(mu)) && scalar_of(mu) >= 0.0)) bad("mu", scalar_of(mu), "[0, inf)");
    if (!(std::isfinite(scalar_of(g_star)) && scalar_of(g_star) > 0.0))
      bad("G*", scalar_of(g_star), "(0, inf) Pa");
  }
};

// Per-contact history: the spring and the work it has dissipated by sliding. Four doubles, so
// it fits a StateSlot like the normal laws' states.
template <class T>
struct TangentialState {
  Vec3<T> xi{T(0.0), T(0.0), T(0.0)};  // tangential spring displacement [m], in the contact plane
  T dissipated{0.0};                   // friction work mu F_n |slip| summed over the history [J]
};

template <class T>
struct TangentialOutput {
  Vec3<T> force;    // F_t on body i [N], in the contact plane
  T stiffness;      // k_t = 8 G* a [N/m] (the stable time step must see it)
  T dissipated;     // friction work of this step [J], >= 0
  T work;           // work done on the contact this step, -F_t.du_t by the trapezoid rule [J]
                    // (stored in the spring or dissipated: the energy bookkeeping's share)
  bool sliding;     // the step ended on the Coulomb limit
};

template <class T>
T dot3(const Vec3<T>& a, const Vec3<T>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// k_t = 8 G* a (Mindlin 1949).
template <class T>
T tangential_stiffness(const T& g_star, const T& a) {
  return T(8.0) * g_star * a;
}

// take ? a : b, for a double or a Jet. The kernel below picks with it instead of branching: every
// quantity is computed and the result chosen, so that the engine can run it across contacts in
// SIMD lanes (engine.cpp, tangential_lanes) and a contact's sliding, which changes from contact
// to contact with no pattern, costs no mispredicted branch. The picked values are the same
// bits as the branches'.
template <class T>
[[gnu::always_inline]] inline T pick(bool take, const T& a, const T& b) {
  return take ? a : b;
}

// xi rotated into the plane of unit normal n, its length kept (Luding 2008, eq. 17).
// inv_len2 = 1 / |xi|^2, taken by the caller from the stored spring alone (it does not wait for
// n): the rescale then needs no division after n is known, which it is last of all.
template <class T>
[[gnu::always_inline]] inline Vec3<T> rotate_into_plane(const Vec3<T>& xi, const Vec3<T>& n, const T& inv_len2) {
  using std::sqrt;
  const T along = dot3(xi, n);
  const Vec3<T> r{xi[0] - along * n[0], xi[1] - along * n[1], xi[2] - along * n[2]};
  // sqrt(old / new) = (1 - s)^(-1/2), s = along^2 / |xi|^2 the squared sine of the spring's tilt
  // out of the plane. A step tilts a contact by little: for s < 1e-4 the series to s^3 is the
  // root to within 35 s^4 / 128 < 3e-17, below one rounding; the root is for a contact turned by
  // more than 0.01 rad in a step.
  const T s = along * along * inv_len2;
  const bool small = scalar_of(s) < 1e-4;
  const T series = T(1.0) + s * (T(0.5) + s * (T(0.375) + s * T(0.3125)));
  const T new_len2 = dot3(r, r);
  const T root = sqrt(T(1.0) / (inv_len2 * new_len2));
  // xi along n (a 90 degree turn in one step): no direction left in the plane, the spring is
  // lost. "Along n" to within 1e-12 of its length: below that, r is the rounding of xi - along n,
  // not a direction in the plane: rescaled to |xi|, it stood out of the plane
  // (tests/dem/test_tangential_lanes.cpp checks the force lies in it).
  const bool lost = !small && !(scalar_of(new_len2 * inv_len2) > 1e-24);
  const T scale = pick(small, series, root);
  Vec3<T> out;
  for (int c = 0; c < 3; ++c) out[c] = pick(lost, T(0.0), r[c] * scale);
  return out;
}

// One step: n the current unit normal, du the relative displacement increment of i w.r.t. j
// (its normal part is dropped here), f_n >= 0 the normal force of this step, a the normal law's
// contact radius. Updates `s`.
// Inlined into the force pass: called once per touching contact a step, its output and the
// state otherwise go through memory.
template <class T>
[[gnu::always_inline]] inline TangentialOutput<T> tangential(const Vec3<T>& n, const Vec3<T>& du, const T& f_n,
                                                             const T& a, const TangentialParams<T>& p,
                                                             TangentialState<T>& s) {
  using std::sqrt;
  const T zero(0.0);
  const T k = tangential_stiffness(p.g_star, a);
  // No contact area or no normal force: no spring, nothing to slide against (the history is
  // dropped, as a contact that opens loses it).
  const bool on = (scalar_of(k) > 0.0) & (scalar_of(f_n) > 0.0);
  const T limit = p.mu * f_n;  // Coulomb: |F_t| <= mu F_n
  const T xi_max = limit / k;  // the spring length on the Coulomb cone, mu F_n / k
  const T len2_stored = dot3(s.xi, s.xi);
  // A new contact's spring (0) has no plane to leave.
  const bool has_plane = scalar_of(len2_stored) > 0.0;
  const Vec3<T> turned = rotate_into_plane(s.xi, n, T(1.0) / len2_stored);
  Vec3<T> xi, du_t;
  for (int c = 0; c < 3; ++c) xi[c] = pick(has_plane, turned[c], s.xi[c]);
  const Vec3<T> xi_start = xi;
  const T du_n = dot3(du, n);
  for (int c = 0; c < 3; ++c) {
    du_t[c] = du[c] - du_n * n[c];
    xi[c] += du_t[c];
  }

  const T len2 = dot3(xi, xi);
  // Squared, against xi_max, which was ready before the spring was.
  const bool slides = scalar_of(len2) > scalar_of(xi_max * xi_max);
  const T len = sqrt(len2);
  const T scale = pick(slides, xi_max / len, T(1.0));
  for (auto& c : xi) c *= scale;
  // The slip is the part of the trial spring that did not stay elastic; the force along it
  // is mu F_n, so that is the work turned into heat.
  const T dissipated = pick(slides, limit * (len - xi_max), zero);

  TangentialOutput<T> out;
  for (int c = 0; c < 3; ++c) {
    s.xi[c] = pick(on, xi[c], zero);
    out.force[c] = pick(on, -k * xi[c], zero);
  }
  out.stiffness = pick(on, k, zero);
  out.dissipated = pick(on, dissipated, zero);
  s.dissipated += out.dissipated;
  // -0.5 (F_start + F_end).du_t with F = -k xi: exact while the spring sticks at constant k.
  out.work = pick(on, T(0.5) * k * dot3(Vec3<T>{xi_start[0] + xi[0], xi_start[1] + xi[1], xi_start[2] + xi[2]}, du_t),
                  zero);
  out.sliding = on & slides;
  return out;
}

}  // namespace densa::laws
