// Mirror rule (physics.md): a rigid frictionless wall acts as the particle's mirror image, i.e.
// a wall overlap delta_w is the pair contact with delta = 2 delta_w, R* = R/2. Each law at a
// wall is checked against an expression for a sphere on a rigid flat written out here, in R and
// delta_w, without wall_geometry or the pair form, and against FE reference data: a wrong
// factor in the rule moves every check by a factor of about 2.
#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <numbers>

#include "dem/laws/harthong.hpp"
#include "dem/laws/hertz.hpp"
#include "dem/laws/storakers.hpp"

using namespace densa::laws;

namespace {
const double radius = 0.15e-3;
// A sphere whose centre is `gap` above the plane z = 0, and its image at z = -gap.
ContactGeometry<double> image_pair(double gap) { return pair_geometry(radius, radius, 2 * gap); }

// Storåkers, Biwa & Larsson (1997), as quoted in physics.md, computed here from the formula:
// K(m) = pi 2^(1 - 3/(2m)) 3^(1 - 1/m) c^(2 + 1/m), c^2 = 1.43 exp(-0.97/m).
double k_of_m(double m) {
  const double c2 = 1.43 * std::exp(-0.97 / m);
  return std::numbers::pi * std::pow(2.0, 1.0 - 1.5 / m) * std::pow(3.0, 1.0 - 1.0 / m) *
         std::pow(c2, 1.0 + 0.5 / m);
}

// Sphere of radius R on a rigid flat, indented by delta_w: the pair law with delta = 2 delta_w,
// R* = R/2 written out, F = 2^(1/m) K sigma0 R^(1 - 1/(2m)) delta_w^(1 + 1/(2m)).
double storakers_rigid_flat(double sigma0, double m, double r, double dw) {
  return std::pow(2.0, 1.0 / m) * k_of_m(m) * sigma0 * std::pow(r, 1.0 - 0.5 / m) *
         std::pow(dw, 1.0 + 0.5 / m);
}

// The Harthong law's FE-cell definition (a rigid face indenting the sphere by h, R the sphere
// radius), integrated in closed form below rho0: F(h) = 2 sigma0 R^2 [a1/b1 (e^(b1 x) - 1) -
// a2/b2 (e^(-b2 x) - 1)], x = h/R.
double harthong_fe_cell(const HarthongCoeffs<double>& c, double sigma0, double r, double h) {
  const double x = h / r;
  return 2 * sigma0 * r * r * (c.a1 / c.b1 * std::expm1(c.b1 * x) - c.a2 / c.b2 * std::expm1(-c.b2 * x));
}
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

TEST_CASE("Storakers K(m) from its formula matches the quoted values", "[laws][mirror][storakers]") {
  // Values quoted in storakers.hpp and physics.md (three decimals).
  CHECK(k_of_m(4.17) == Approx(12.985).epsilon(1e-4));
  CHECK(k_of_m(3.33) == Approx(10.705).epsilon(1e-4));
  for (double m : {1.5, 3.33, 4.17, 20.0}) CHECK(storakers_prefactor(m) == Approx(k_of_m(m)).epsilon(1e-14));
}

TEST_CASE("Storakers against a rigid wall: the mirror rule gives the rigid-flat closed form",
          "[laws][mirror][storakers]") {
  for (double m : {4.17, 3.33}) {
    const StorakersParams<double> p{20.5e6, m, 9.92e9};
    for (double dw : {1e-7, 1e-6, 5e-6}) {
      const auto w = wall_geometry(radius, radius - dw);
      CHECK(storakers(w.delta, w.r_star, p, {}).force ==
            Approx(storakers_rigid_flat(p.sigma0, m, radius, dw)).epsilon(1e-12));
    }
  }
}

TEST_CASE("Storakers against a wall is within the FE unit cell's stated band",
          "[laws][mirror][storakers]") {
  // Reference data: the closed-die FE unit cell (CalculiX; a rigid face, a stiff C3D8 block,
  // indents the sphere, which is the wall contact), rows of datasets/fe/{lead,copper}_sc_die.csv
  // at u/R 0.023-0.031. Lateral edges stay 2R, so the face's indentation is
  // delta_w = R - Lz/2 with Lz = (4/3 pi R^3) / (rho 4 R^2). datasets/README.md: there the FE
  // force is 0.76-0.78 of Storakers (mostly the closed form's own excess; bench/logs/fe-mesh-2026-12-16.txt), mesh uncertainty 3-5 %. A wrong factor
  // of 2 in delta or R* scales Storakers by 2^(1 +- 1/(2m)), about 1.8-2.2, out of this band.
  struct Row {
    double sigma0, m, rho, fz;
  };
  const std::array<Row, 6> rows{{{20.5e6, 4.17, 0.535825908, 0.08261736},
                                 {20.5e6, 4.17, 0.5381329142, 0.09708752},
                                 {20.5e6, 4.17, 0.5404399203, 0.11097032},
                                 {500e6, 3.33, 0.535825908, 1.5044692},
                                 {500e6, 3.33, 0.5381329142, 1.78847},
                                 {500e6, 3.33, 0.5404399203, 2.0423972}}};
  for (const auto& r : rows) {
    const double lz = 4.0 / 3.0 * std::numbers::pi * radius / (4 * r.rho);
    const auto w = wall_geometry(radius, lz / 2);
    const StorakersParams<double> p{r.sigma0, r.m, 1e12};
    const double ratio = r.fz / storakers(w.delta, w.r_star, p, {}).force;
    INFO("m " << r.m << ", rho " << r.rho << ": F_FE / F_Storakers = " << ratio);
    CHECK(ratio > 0.70);
    CHECK(ratio < 0.90);
  }
}

TEST_CASE("Harthong against a wall and in a symmetric pair: the FE-cell integral",
          "[laws][mirror][harthong]") {
  // Integrate the FE-cell definition, a rigid face indenting the sphere by h = delta_w,
  // F = int 2 sigma0 R S(h/R) dh (below rho0), in closed form; the law is stepped to it.
  const HarthongParams<double> p{HarthongCoeffs<double>::from_m(4.17), 20.5e6, 9.92e9};
  const double dw = 0.04 * radius;
  const double expected = harthong_fe_cell(p.coeffs, p.sigma0, radius, dw);
  const int n = 2000;
  HarthongState<double> s{};
  double f = 0.0;
  for (int i = 1; i <= n; ++i) {
    const auto g = wall_geometry(radius, radius - dw * i / n);
    const auto out = harthong(g.delta, g.r_star, 0.45, p, s);
    s = out.state;
    f = out.force;
  }
  CHECK(f == Approx(expected).epsilon(1e-6));
  // Two equal spheres pressed together, centres 2R - 2 dw apart: by symmetry the mid-plane is
  // the FE cell's rigid face and each sphere is indented by dw, so the same closed form holds.
  HarthongState<double> sp{};
  double fp = 0.0;
  for (int i = 1; i <= n; ++i) {
    const auto g = pair_geometry(radius, radius, 2 * radius - 2 * dw * i / n);
    const auto out = harthong(g.delta, g.r_star, 0.45, p, sp);
    sp = out.state;
    fp = out.force;
  }
  CHECK(fp == Approx(expected).epsilon(1e-6));
}
