// Mirror rule (physics.md): a rigid frictionless wall acts as the particle's mirror image.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/laws/harthong.hpp"
#include "dem/laws/hertz.hpp"
#include "dem/laws/storakers.hpp"

using namespace densa::laws;

namespace {
const double radius = 0.15e-3;
// A sphere whose centre is `gap` above the plane z = 0, and its image at z = -gap.
ContactGeometry<double> image_pair(double gap) { return pair_geometry(radius, radius, 2 * gap); }
}  // namespace

TEST_CASE("Wall geometry equals the pair with the mirror image", "[laws][mirror]") {
  for (double gap : {0.99 * radius, 0.95 * radius, 0.8 * radius}) {
    const auto w = wall_geometry(radius, gap);
    const auto p = image_pair(gap);
    CHECK(w.delta == Approx(p.delta).epsilon(1e-14));
    CHECK(w.r_star == Approx(p.r_star).epsilon(1e-14));
    CHECK(w.delta == Approx(2 * (radius - gap)));
  }
}

TEST_CASE("Hertz against a rigid wall: the mirror rule gives the rigid-flat closed form",
          "[laws][mirror][hertz]") {
  // Sphere on a rigid flat: F = 4/3 E/(1-nu^2) sqrt(R) delta_w^1.5 (Johnson 1985, eq. 4.22).
  const double e = 16e9, nu = 0.44;
  const HertzParams<double> p{effective_modulus(e, nu, e, nu)};
  for (double dw : {1e-7, 1e-6, 5e-6}) {
    const auto g = wall_geometry(radius, radius - dw);
    const double rigid_flat = 4.0 / 3.0 * e / (1 - nu * nu) * std::sqrt(radius) * std::pow(dw, 1.5);
    CHECK(hertz(g.delta, g.r_star, p).force == Approx(rigid_flat).epsilon(1e-12));
  }
}

TEST_CASE("Storakers against a wall equals the pair with its image", "[laws][mirror][storakers]") {
  const StorakersParams<double> p{20.5e6, 4.17, 9.92e9};
  for (double dw : {1e-7, 1e-6, 5e-6}) {
    const auto w = wall_geometry(radius, radius - dw);
    const auto i = image_pair(radius - dw);
    CHECK(storakers(w.delta, w.r_star, p, {}).force ==
          Approx(storakers(i.delta, i.r_star, p, {}).force).epsilon(1e-12));
  }
}

TEST_CASE("Harthong against a wall: h is the wall overlap and R the particle radius",
          "[laws][mirror][harthong]") {
  // Independent of the pair form: integrate the FE-cell definition, a rigid face indenting the
  // sphere by h = delta_w, F = int 2 sigma0 R S(h/R) dh (below rho0).
  const HarthongParams<double> p{HarthongCoeffs<double>::from_m(4.17), 20.5e6, 9.92e9};
  const double dw = 0.04 * radius;
  const auto& c = p.coeffs;
  const double x = dw / radius;
  const double expected = 2 * p.sigma0 * radius * radius *
                          (c.a1 / c.b1 * std::expm1(c.b1 * x) - c.a2 / c.b2 * std::expm1(-c.b2 * x));
  HarthongState<double> s{};
  double f = 0.0;
  for (int i = 1; i <= 2000; ++i) {
    const auto g = wall_geometry(radius, radius - dw * i / 2000);
    const auto out = harthong(g.delta, g.r_star, 0.45, p, s);
    s = out.state;
    f = out.force;
  }
  CHECK(f == Approx(expected).epsilon(1e-6));
  // ... and the pair with the image, stepped the same way, gives the same force.
  HarthongState<double> si{};
  double fi = 0.0;
  for (int i = 1; i <= 2000; ++i) {
    const auto g = image_pair(radius - dw * i / 2000);
    const auto out = harthong(g.delta, g.r_star, 0.45, p, si);
    si = out.state;
    fi = out.force;
  }
  CHECK(fi == Approx(f).epsilon(1e-12));
}
