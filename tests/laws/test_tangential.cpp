// Tangential contact (Mindlin linear spring + Coulomb sliding): closed forms only. The
// stiffness and the Coulomb limit the tests compare with are computed here from the materials,
// never read back from the kernel.
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>

#include "dem/laws/harthong.hpp"
#include "dem/laws/hertz.hpp"
#include "dem/laws/storakers.hpp"
#include "dem/laws/tangential.hpp"

using namespace densa::laws;

namespace {

// Lead-like pair: E = 16 GPa, nu = 0.44; a 50 um contact radius; F_n = 2 N; mu = 0.3.
constexpr double kE = 16e9, kNu = 0.44, kA = 50e-6, kFn = 2.0, kMu = 0.3;
// 1/G* = 2 * 2 (2 - nu)(1 + nu)/E for two equal bodies; k_t = 8 G* a.
const double kGStar = kE / (4.0 * (2.0 - kNu) * (1.0 + kNu));
const double kKt = 8.0 * kGStar * kA;
const double kUStar = kMu * kFn / kKt;  // tangential displacement at the onset of sliding

double norm(const Vec3<double>& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

}  // namespace

TEST_CASE("Tangential: G* of Mindlin from the materials", "[laws][tangential]") {
  CHECK(effective_shear_modulus(kE, kNu, kE, kNu) == Approx(kGStar).epsilon(1e-14));
  // G = E / (2 (1 + nu)); a rigid partner leaves G / (2 - nu) of the soft body.
  const double g = 120e9 / (2.0 * (1.0 + 0.34));
  CHECK(effective_shear_modulus(120e9, 0.34, 1e30, 0.3) == Approx(g / (2.0 - 0.34)).epsilon(1e-12));
}

TEST_CASE("Tangential: oblique loading at fixed normal force sticks, then slides at mu F_n",
          "[laws][tangential]") {
  const TangentialParams<double> p{kMu, kGStar};
  TangentialState<double> s;
  const Vec3<double> n{0.0, 0.0, 1.0};
  // Oblique path: tangential direction (1, 1, 0)/sqrt(2) plus a normal part the kernel drops.
  const double step = kUStar / 100.0;
  const double e = 1.0 / std::sqrt(2.0);
  const Vec3<double> du{step * e, step * e, 0.7 * step};
  CHECK(tangential_stiffness(kGStar, kA) == Approx(kKt).epsilon(1e-14));
  for (int i = 1; i <= 300; ++i) {
    const auto o = tangential(n, du, kFn, kA, p, s);
    const double u = i * step;
    CHECK(o.force[2] == 0.0);
    CHECK(o.force[0] == Approx(o.force[1]).epsilon(1e-12));  // opposite to the displacement
    CHECK(o.force[0] < 0.0);
    CHECK(o.stiffness == Approx(kKt).epsilon(1e-14));
    if (u < kUStar * (1.0 - 1e-9)) {
      CHECK(norm(o.force) == Approx(kKt * u).epsilon(1e-10));
      CHECK_FALSE(o.sliding);
      CHECK(o.dissipated == 0.0);
    } else if (u > kUStar * (1.0 + 1e-9)) {
      CHECK(norm(o.force) == Approx(kMu * kFn).epsilon(1e-12));
      CHECK(o.sliding);
      CHECK(o.dissipated == Approx(kMu * kFn * step).epsilon(1e-8));  // beyond the first slip
    }
  }
  // Everything past u* has slid: the counter holds mu F_n (u - u*).
  CHECK(s.dissipated == Approx(kMu * kFn * (300 * step - kUStar)).epsilon(1e-9));
}

TEST_CASE("Tangential: a full load-reversal cycle dissipates 4 mu F_n (U - u*)", "[laws][tangential]") {
  const TangentialParams<double> p{kMu, kGStar};
  TangentialState<double> s;
  const Vec3<double> n{0.0, 0.0, 1.0};
  // u* = 100 steps exactly (up to rounding), U = 3 u*: the kinks fall on step points, so the
  // trapezoidal loop area is exact.
  const double step = kUStar / 100.0;
  const int amplitude = 300;
  double kernel_work = 0.0;  // the kernel's own work output, summed
  auto drive = [&](int from, int to, double& work) {
    const int dir = to > from ? 1 : -1;
    double f_old = kKt * s.xi[0];  // force the driver pushes with, -F_t = k_t xi
    for (int i = from; i != to; i += dir) {
      kernel_work += tangential(n, Vec3<double>{dir * step, 0.0, 0.0}, kFn, kA, p, s).work;
      const double f_new = kKt * s.xi[0];
      work += 0.5 * (f_old + f_new) * dir * step;
      f_old = f_new;
    }
  };
  double first = 0.0;
  drive(0, amplitude, first);  // virgin loading to U
  const double w0 = s.dissipated;
  CHECK(w0 == Approx(kMu * kFn * (amplitude * step - kUStar)).epsilon(1e-9));
  CHECK(kernel_work == Approx(first).epsilon(1e-9));  // work of the virgin loading
  kernel_work = 0.0;
  double loop = 0.0;
  drive(amplitude, -amplitude, loop);  // U -> -U
  drive(-amplitude, amplitude, loop);  // -U -> U
  const double expected = 4.0 * kMu * kFn * (amplitude * step - kUStar);
  CHECK(loop == Approx(expected).epsilon(1e-6));                 // the hysteresis loop's area
  CHECK(s.dissipated - w0 == Approx(expected).epsilon(1e-9));    // the kernel's counter
  CHECK(kernel_work == Approx(expected).epsilon(1e-6));          // its work over the loop
  // The spring is back where the cycle started, on the Coulomb cone.
  CHECK(-kKt * s.xi[0] == Approx(-kMu * kFn).epsilon(1e-12));
}

TEST_CASE("Tangential: a rotating contact plane carries xi along, length and |F_t| kept",
          "[laws][tangential]") {
  const TangentialParams<double> p{kMu, kGStar};
  // The normal turns about y by dtheta a step to 0.5 rad, no relative displacement: 1 mrad, and
  // either side of the kernel's switch from its series (tilt^2 < 1e-4) to the root, and 0.25 rad.
  for (const double dtheta : {1e-3, 0.0099, 0.0101, 0.25}) {
    CAPTURE(dtheta);
    TangentialState<double> s;
    // Half of the Coulomb limit along x, normal z.
    tangential(Vec3<double>{0.0, 0.0, 1.0}, Vec3<double>{0.5 * kUStar, 0.0, 0.0}, kFn, kA, p, s);
    const double len = 0.5 * kUStar;
    REQUIRE(norm(s.xi) == Approx(len).epsilon(1e-14));
    const int steps = static_cast<int>(std::lround(0.5 / dtheta));
    for (int i = 1; i <= steps; ++i) {
      const double th = i * dtheta;
      const Vec3<double> n{std::sin(th), 0.0, std::cos(th)};
      const auto o = tangential(n, Vec3<double>{0.0, 0.0, 0.0}, kFn, kA, p, s);
      CHECK(std::abs(dot3(s.xi, n)) < 1e-14 * len);             // in the plane
      CHECK(norm(s.xi) == Approx(len).epsilon(2e-15 * i + 1e-15));  // length kept, each step
      CHECK(norm(o.force) == Approx(kKt * len).epsilon(1e-12));  // |F_t| unchanged
      CHECK_FALSE(o.sliding);
      // In-plane rotation: xi is the old one turned with the plane, (cos th, 0, -sin th) |xi|.
      CHECK(s.xi[0] == Approx(len * std::cos(th)).epsilon(1e-12));
      CHECK(s.xi[2] == Approx(-len * std::sin(th)).epsilon(1e-12));
    }
    CHECK(s.dissipated == 0.0);
  }
}

TEST_CASE("Tangential: mu = 0 gives no tangential force", "[laws][tangential]") {
  const TangentialParams<double> p{0.0, kGStar};
  TangentialState<double> s;
  const Vec3<double> n{0.0, 0.0, 1.0};
  for (int i = 0; i < 10; ++i) {
    const auto o = tangential(n, Vec3<double>{1e-7, -2e-7, 0.0}, kFn, kA, p, s);
    CHECK(norm(o.force) == 0.0);
    CHECK(o.dissipated == 0.0);  // nothing resists the slip: no work
  }
  CHECK(norm(s.xi) == 0.0);
}

TEST_CASE("Tangential: no normal force or no contact area, no spring", "[laws][tangential]") {
  const TangentialParams<double> p{kMu, kGStar};
  TangentialState<double> s;
  const Vec3<double> n{0.0, 0.0, 1.0};
  tangential(n, Vec3<double>{0.2 * kUStar, 0.0, 0.0}, kFn, kA, p, s);
  REQUIRE(norm(s.xi) > 0.0);
  CHECK(norm(tangential(n, Vec3<double>{0.0, 0.0, 0.0}, 0.0, kA, p, s).force) == 0.0);
  CHECK(norm(s.xi) == 0.0);
  tangential(n, Vec3<double>{0.2 * kUStar, 0.0, 0.0}, kFn, kA, p, s);
  CHECK(norm(tangential(n, Vec3<double>{0.0, 0.0, 0.0}, kFn, 0.0, p, s).force) == 0.0);
}

TEST_CASE("Tangential: parameters validate mu >= 0 and G* > 0", "[laws][tangential]") {
  CHECK_NOTHROW(TangentialParams<double>{0.0, kGStar}.validate());
  CHECK_THROWS_AS((TangentialParams<double>{-0.1, kGStar}.validate()), std::invalid_argument);
  CHECK_THROWS_AS((TangentialParams<double>{0.3, 0.0}.validate()), std::invalid_argument);
  CHECK_THROWS_AS((TangentialParams<double>{NAN, kGStar}.validate()), std::invalid_argument);
}

TEST_CASE("Tangential: each law's contact radius is its own closed form", "[laws][tangential]") {
  const double r_star = 50e-6, e_star = 9e9;
  for (double delta : {1e-8, 1e-7, 2e-6, 1e-5}) {
    // Hertz: a = sqrt(R* delta), and hertz.hpp's stiffness is 2 E* a.
    CHECK(hertz_contact_radius(delta, r_star) == Approx(std::sqrt(r_star * delta)).epsilon(1e-14));
    CHECK(hertz_contact_radius(delta, r_star) ==
          Approx(hertz(delta, r_star, HertzParams<double>{e_star}).stiffness / (2.0 * e_star))
              .epsilon(1e-12));
    // Storåkers: the area A = 2 pi c^2 R* delta, c^2 = 1.43 exp(-0.97/m), so a = sqrt(A / pi).
    for (double m : {3.33, 4.17}) {
      const double c2 = 1.43 * std::exp(-0.97 / m);
      const double area = 2.0 * kPi * c2 * r_star * delta;
      const auto sp = with_cache(StorakersParams<double>{10e6, m, e_star});
      CHECK(storakers_contact_radius(delta, r_star, sp) == Approx(std::sqrt(area / kPi)).epsilon(1e-12));
      // Without the cache it computes c^2 itself.
      CHECK(storakers_contact_radius(delta, r_star, StorakersParams<double>{10e6, m, e_star}) ==
            Approx(std::sqrt(area / kPi)).epsilon(1e-12));
    }
    // Harthong: the truncated spheres' a = sqrt(2 R* delta), that of its unloading stiffness
    // 2 E* a.
    CHECK(harthong_contact_radius(delta, r_star) == Approx(std::sqrt(2.0 * r_star * delta)).epsilon(1e-14));
    CHECK(harthong_contact_radius(delta, r_star) ==
          Approx(harthong_unloading_stiffness(delta, r_star, e_star) / (2.0 * e_star)).epsilon(1e-12));
  }
  CHECK(hertz_contact_radius(-1e-7, r_star) == 0.0);
  CHECK(harthong_contact_radius(0.0, r_star) == 0.0);
  CHECK(storakers_contact_radius(-1e-7, r_star, StorakersParams<double>{10e6, 4.17, e_star}) == 0.0);
}
