// Harthong high-density law: coefficients from m, S, the integrated low-density closed form,
// physics.md's reference numbers, Storåkers at low density, unloading, the rho guard.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "dem/laws/harthong.hpp"
#include "dem/laws/storakers.hpp"

using namespace densa::laws;

namespace {
// Integrated loading curve below rho0 (density term off), typed out from the S formula:
// F(h) = 2 sigma0 R^2 [a1/b1 (exp(b1 h/R) - 1) + a2/b2 (1 - exp(-b2 h/R))]
double low_density_force(const HarthongCoeffs<double>& c, double sigma0, double radius, double h) {
  const double x = h / radius;
  return 2 * sigma0 * radius * radius *
         (c.a1 / c.b1 * std::expm1(c.b1 * x) - c.a2 / c.b2 * std::expm1(-c.b2 * x));
}

// Loads a contact in n equal overlap steps with the DEM kernel.
HarthongOutput<double> load(double delta, double r_star, double rho, const HarthongParams<double>& p,
                            int n, HarthongState<double> s = {}) {
  HarthongOutput<double> out{};
  const double d0 = s.h_max / indentation_per_overlap(p.h_convention);
  for (int i = 1; i <= n; ++i) {
    out = harthong(d0 + (delta - d0) * i / n, r_star, rho, p, s);
    s = out.state;
  }
  return out;
}

HarthongParams<double> lead_params(HConvention c = HConvention::half_overlap) {
  return {HarthongCoeffs<double>::from_m(4.17), 20.5e6, 9.92e9, c};
}
}  // namespace

TEST_CASE("Harthong coefficients from m match physics.md's derived values", "[laws][harthong]") {
  const auto lead = HarthongCoeffs<double>::from_m(4.17);
  CHECK(lead.a1 == Approx(0.8309).margin(1e-4));
  CHECK(lead.a2 == Approx(4.7238).margin(1e-4));
  CHECK(lead.a3 == Approx(13.20).margin(5e-3));
  CHECK(lead.b1 == Approx(1.960).margin(1e-3));
  CHECK(lead.b2 == 8.0);
  CHECK(lead.rho0 == 0.52);
  CHECK(harthong_s(lead, 0.0, 0.5) == Approx(5.555).margin(1e-3));
  // physics.md derives copper's values with 1/m = 0.30 exactly (m = 3.33 rounded).
  const auto copper = HarthongCoeffs<double>::from_m(1.0 / 0.3);
  CHECK(copper.a1 == Approx(0.7960).margin(1e-4));
  CHECK(copper.a2 == Approx(3.8947).margin(1e-4));
  CHECK(copper.a3 == Approx(12.75).margin(5e-3));
  CHECK(copper.b1 == Approx(2.0125).margin(1e-4));
  CHECK(harthong_s(copper, 0.0, 0.5) == Approx(4.691).margin(1e-3));
}

TEST_CASE("Harthong S matches the formula above rho0", "[laws][harthong]") {
  const HarthongCoeffs<double> c{0.8, 4.7, 13.2, 1.96, 8.0, 0.52};
  for (double x : {0.0, 0.05, 0.2})
    for (double rho : {0.6, 0.9, 0.98}) {
      const double expected = 0.8 * std::exp(1.96 * x) + 4.7 * std::exp(-8.0 * x) +
                              13.2 * (rho - 0.52) * (rho - 0.52) / (1 - rho);
      CHECK(harthong_s(c, x, rho) == Approx(expected).epsilon(1e-13));
    }
}

TEST_CASE("Harthong incremental loading converges to the integrated closed form",
          "[laws][harthong]") {
  const auto p = lead_params();
  const double radius = 0.15e-3, rs = radius / 2;
  for (double dr : {0.02, 0.1}) {
    const double delta = dr * radius;
    const auto out = load(delta, rs, 0.4, p, 2000);
    CHECK(out.force == Approx(low_density_force(p.coeffs, p.sigma0, radius, delta / 2)).epsilon(1e-6));
  }
}

TEST_CASE("Harthong F/(sigma0 R^2) matches physics.md's numbers for both h conventions",
          "[laws][harthong]") {
  const double radius = 0.15e-3, rs = radius / 2, s0r2 = 20.5e6 * radius * radius;
  const double dr[3] = {0.02, 0.05, 0.10};
  const double half[3] = {0.108, 0.257, 0.477}, full[3] = {0.209, 0.477, 0.834};
  for (int i = 0; i < 3; ++i) {
    CHECK(load(dr[i] * radius, rs, 0.4, lead_params(), 2000).force / s0r2 ==
          Approx(half[i]).margin(1.5e-3));
    CHECK(load(dr[i] * radius, rs, 0.4, lead_params(HConvention::full_overlap), 2000).force / s0r2 ==
          Approx(full[i]).margin(1.5e-3));
  }
}

TEST_CASE("Harthong below rho0 stays within 25 % of Storakers for 0.02 <= delta/R <= 0.1",
          "[laws][harthong]") {
  // Lead (m = 4.17), as physics.md states it. Below delta/R = 0.02 the ratio grows without
  // bound (the law is linear in h there, Storakers goes as delta^(1 + 1/2m)); for copper
  // (m = 3.33) it is 1.38 at delta/R = 0.02 and 1.28 at 0.03, so that claim is lead's only.
  const double radius = 0.15e-3, rs = radius / 2;
  for (double m : {4.17})
    for (double dr = 0.02; dr <= 0.1 + 1e-12; dr += 0.01) {
      const HarthongParams<double> p{HarthongCoeffs<double>::from_m(m), 20.5e6, 9.9e9};
      const double fh = low_density_force(p.coeffs, p.sigma0, radius, dr * radius / 2);
      const double fs = storakers_loading_force(dr * radius, rs, 20.5e6, m);
      CHECK(std::abs(fh / fs - 1.0) < 0.25);
    }
}

TEST_CASE("Harthong loading stiffness equals dF/ddelta of the integrated curve", "[laws][harthong]") {
  const auto p = lead_params();
  const double radius = 0.15e-3, rs = radius / 2;
  for (double dr : {0.001, 0.03, 0.08}) {
    const double delta = dr * radius, e = delta * 1e-5;
    const double fd = (low_density_force(p.coeffs, p.sigma0, radius, (delta + e) / 2) -
                       low_density_force(p.coeffs, p.sigma0, radius, (delta - e) / 2)) / (2 * e);
    HarthongState<double> s{0.5 * (delta - e), 0.0};
    CHECK(harthong(delta, rs, 0.4, p, s).stiffness == Approx(fd).epsilon(1e-6));
  }
}

TEST_CASE("Harthong unloads elastically, never below zero, and reloads to the loading curve",
          "[laws][harthong]") {
  const auto p = lead_params();
  const double radius = 0.15e-3, rs = radius / 2, rho = 0.7;
  const double d1 = 0.05 * radius, d2 = 0.08 * radius;
  const auto at_d1 = load(d1, rs, rho, p, 500);
  const double k = harthong_unloading_stiffness(d1, rs, p.e_star);
  CHECK(k == Approx(2 * p.e_star * std::sqrt(2 * rs * d1)));
  // Unloading: F = F_max - k (delta_max - delta), clamped at zero.
  auto s = at_d1.state;
  double prev = at_d1.force;
  for (double d = d1; d > 0.0; d -= d1 / 50) {
    const auto u = harthong(d, rs, rho, p, s);
    CHECK(u.force >= 0.0);
    CHECK(u.force <= prev);
    CHECK(u.force == Approx(std::max(0.0, at_d1.force - k * (d1 - d))).margin(1e-12));
    CHECK(u.state.h_max == s.h_max);
    prev = u.force;
  }
  CHECK(harthong(0.0, rs, rho, p, s).force == 0.0);
  // Reload to d1: back on the loading point.
  CHECK(harthong(d1, rs, rho, p, s).force == Approx(at_d1.force).epsilon(1e-12));
  // Continue to d2 in the same steps as a monotone load: same curve.
  const auto reloaded = load(d2, rs, rho, p, 300, s);
  const auto monotone = load(d2, rs, rho, p, 800);
  CHECK(reloaded.force == Approx(monotone.force).epsilon(1e-5));
}

TEST_CASE("Harthong load-unload cycles absorb work at rho 0.99 and at tiny overlap",
          "[laws][harthong]") {
  // Random closed paths in delta around the largest overlap, one law evaluation per step (steps
  // as coarse as the excursion). The work done on the contact over a closed path must be >= 0:
  // the force is the law's exact path, the elastic line up to delta_max and the loading
  // increment's straight line beyond it, so each step's work is a trapezoid (split at
  // delta_max where a step crosses it); the engine's own bookkeeping, one trapezoid per step,
  // must be >= 0 too. After each step the unloading line passes through (delta_max, F_max)
  // and is at least as stiff as Sneddon's 2 E* sqrt(2 R* delta_max) and as every loading
  // secant (F_new - F_old)/(delta_new - delta_old) seen so far, both computed here.
  struct Case {
    const char* what;
    HarthongParams<double> p;
    double delta_over_r, rho, rho_jitter;
  };
  // Copper: datasets/materials.toml, E* = E / (2 (1 - nu^2)) for two equal spheres.
  const HarthongParams<double> copper{HarthongCoeffs<double>::from_m(3.33), 500e6,
                                      120e9 / (2 * (1 - 0.34 * 0.34))};
  const Case cases[] = {{"copper rho 0.99, h/R 0.2", copper, 0.4, 0.99, 0.0},
                        {"lead rho 0.99, h/R 0.2", lead_params(), 0.4, 0.99, 0.0},
                        {"copper rho 0.985-0.995 (DEM-like jitter)", copper, 0.4, 0.99, 0.005},
                        {"copper tiny overlap", copper, 1e-6, 0.6, 0.0},
                        {"lead tiny overlap", lead_params(), 1e-6, 0.6, 0.0},
                        {"lead rho 0.9", lead_params(), 0.1, 0.9, 0.0}};
  const double radius = 0.15e-3, rs = radius / 2;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& c : cases) {
    INFO(c.what);
    const double d0 = c.delta_over_r * radius, e = 1e-3 * d0;  // excursions of ~1e-3 delta
    HarthongState<double> s = load(d0, rs, c.rho, c.p, 200).state;
    double delta = d0, force = s.f_max, max_secant = 0.0;
    int violations = 0, line_misses = 0, soft = 0, loaded = 0;
    for (int cycle = 0; cycle < 300; ++cycle) {
      // Each cycle starts a little below the largest overlap (reached by unloading there).
      delta = s.h_max / indentation_per_overlap(c.p.h_convention) - 2 * e * u(rng);
      force = harthong(delta, rs, c.rho, c.p, s).force;
      const double start = delta, f_start = force;
      double work = 0.0, trapezoids = 0.0, scale = 0.0;
      const int n = 2 + static_cast<int>(u(rng) * 5);
      for (int i = 0; i <= n; ++i) {
        // n random points in [start - e, start + 3e], then back to the start.
        const double next = i < n ? start + e * (4 * u(rng) - 1) : start;
        const double rho = c.rho + c.rho_jitter * (2 * u(rng) - 1);
        const HarthongState<double> before = s;
        const double dmax = before.h_max / indentation_per_overlap(c.p.h_convention);
        const auto o = harthong(next, rs, rho, c.p, s);
        s = o.state;
        if (next > dmax) {  // elastic line to delta_max, then the loading increment
          const double fa = delta < dmax ? before.f_max : force, da = std::max(delta, dmax);
          work += 0.5 * (force + before.f_max) * (std::max(dmax - delta, 0.0)) +
                  0.5 * (fa + o.force) * (next - da);
          max_secant = std::max(max_secant, (o.force - before.f_max) / (next - dmax));
          ++loaded;
        } else {
          work += 0.5 * (force + o.force) * (next - delta);
        }
        trapezoids += 0.5 * (force + o.force) * (next - delta);
        scale += 0.5 * (force + o.force) * std::abs(next - delta);
        delta = next;
        force = o.force;
        // The unloading line through (delta_max, F_max), at least as stiff as both bounds.
        const double dm = s.h_max / indentation_per_overlap(c.p.h_convention), dd = 1e-3 * e;
        const double at = harthong(dm, rs, rho, c.p, s).force;
        const double below = harthong(dm - dd, rs, rho, c.p, s).force;
        if (at != s.f_max) ++line_misses;
        const double slope = (at - below) / dd;
        const double sneddon = 2 * c.p.e_star * std::sqrt(2 * rs * dm);
        if (slope < (1 - 1e-6) * std::max(sneddon, max_secant)) ++soft;
      }
      // Back at the start the force is at most what it was (lower once the path loaded).
      CHECK(force <= f_start * (1 + 1e-12));
      if (work < -1e-12 * scale || trapezoids < -1e-12 * scale) {
        ++violations;
        INFO("cycle " << cycle << ": work " << work << " J, trapezoids " << trapezoids << " J");
        CHECK(false);
      }
    }
    CHECK(loaded > 300);  // the paths did cross delta_max and load
    CHECK(violations == 0);
    CHECK(line_misses == 0);
    CHECK(soft == 0);
  }
}

TEST_CASE("Harthong guards rho -> 1 with rho_cap and flags it", "[laws][harthong]") {
  const auto p = lead_params();
  const double capped = harthong_s(p.coeffs, 0.1, 0.999999, p.rho_cap);
  CHECK(capped == Approx(harthong_s(p.coeffs, 0.1, p.rho_cap, p.rho_cap)));
  CHECK(std::isfinite(harthong_s(p.coeffs, 0.1, 1.0, p.rho_cap)));
  CHECK(harthong(1e-6, 7.5e-5, 0.9995, p, {}).rho_capped);
  CHECK_FALSE(harthong(1e-6, 7.5e-5, 0.95, p, {}).rho_capped);
}

TEST_CASE("Harthong force scales as sigma0 * length^2", "[laws][harthong]") {
  const auto p = lead_params();
  const double f = load(0.05 * 0.15e-3, 0.075e-3, 0.8, p, 100).force;
  CHECK(load(0.05 * 1.5e-3, 0.75e-3, 0.8, p, 100).force == Approx(100 * f).epsilon(1e-10));
}
