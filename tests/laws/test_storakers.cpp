// Storåkers: published prefactors, closed form, Tabor limit, scaling, stiffness, unloading.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "dem/laws/storakers.hpp"

using namespace densa::laws;

namespace {
// physics.md's formula, typed out independently of the kernel.
double storakers_closed_form(double delta, double rs, double sigma0, double m) {
  const double c = std::sqrt(1.43 * std::exp(-0.97 / m));
  return std::numbers::pi * sigma0 * std::pow(2.0, 1 - 3 / (2 * m)) * std::pow(3.0, 1 - 1 / m) *
         std::pow(c, 2 + 1 / m) * std::pow(rs, 1 - 1 / (2 * m)) * std::pow(delta, 1 + 1 / (2 * m));
}
const StorakersParams<double> lead{20.5e6, 4.17, 9.92e9};
}  // namespace

TEST_CASE("Storakers prefactor K: lead 12.985, copper 10.705 within 0.05 %", "[laws][storakers]") {
  CHECK(storakers_prefactor(4.17) == Approx(12.985).epsilon(5e-4));
  CHECK(storakers_prefactor(3.33) == Approx(10.705).epsilon(5e-4));
}

TEST_CASE("Storakers loading force matches the closed form", "[laws][storakers]") {
  for (double m : {1.5, 3.33, 4.17, 10.0})
    for (double delta : {1e-7, 3e-6, 1.5e-5})
      CHECK(storakers_loading_force(delta, 7.5e-5, 20.5e6, m) ==
            Approx(storakers_closed_form(delta, 7.5e-5, 20.5e6, m)).epsilon(1e-12));
  CHECK(storakers_loading_force(-1e-6, 7.5e-5, 20.5e6, 4.17) == 0.0);
}

TEST_CASE("Storakers mean contact pressure tends to 3 sigma0 as m -> infinity (Tabor)",
          "[laws][storakers]") {
  const double m = 1e8, rs = 1e-4, delta = 1e-6, sigma0 = 100e6;
  const double area = 2 * std::numbers::pi * storakers_c2(m) * rs * delta;
  CHECK(storakers_loading_force(delta, rs, sigma0, m) / area == Approx(3 * sigma0).epsilon(1e-6));
}

TEST_CASE("Storakers force scales as sigma0 * length^2", "[laws][storakers]") {
  const double f = storakers_loading_force(2e-6, 7.5e-5, 20.5e6, 4.17);
  CHECK(storakers_loading_force(2e-5, 7.5e-4, 20.5e6, 4.17) == Approx(100 * f).epsilon(1e-12));
  CHECK(storakers_loading_force(2e-6, 7.5e-5, 41e6, 4.17) == Approx(2 * f).epsilon(1e-12));
}

TEST_CASE("Storakers stiffness equals a finite difference on loading and unloading branches",
          "[laws][storakers]") {
  const double rs = 7.5e-5;
  for (double delta : {1e-7, 1e-6, 1e-5}) {  // loading: fresh state each time
    const double e = delta * 1e-5;
    const double fd = (storakers(delta + e, rs, lead, {}).force -
                       storakers(delta - e, rs, lead, {}).force) / (2 * e);
    CHECK(storakers(delta, rs, lead, {}).stiffness == Approx(fd).epsilon(1e-6));
  }
  const StorakersState<double> loaded{1e-5};
  const double dp = storakers_plastic_overlap(1e-5, rs, lead);
  for (double frac : {0.2, 0.5, 0.9}) {  // elastic branch between delta_p and delta_max
    const double delta = dp + frac * (1e-5 - dp), e = (1e-5 - dp) * 1e-6;
    const double fd = (storakers(delta + e, rs, lead, loaded).force -
                       storakers(delta - e, rs, lead, loaded).force) / (2 * e);
    CHECK(storakers(delta, rs, lead, loaded).stiffness == Approx(fd).epsilon(1e-6));
  }
}

TEST_CASE("Storakers unloading is elastic, keeps the plastic overlap, reloads to the curve",
          "[laws][storakers]") {
  const double rs = 7.5e-5, dmax = 1e-5;
  auto out = storakers(dmax, rs, lead, {});
  const double fmax = out.force;
  REQUIRE(out.state.delta_max == dmax);
  const double dp = storakers_plastic_overlap(dmax, rs, lead);
  CHECK(dp > 0.0);
  CHECK(dp < dmax);
  // Initial unloading slope is Sneddon's 2 E* a_max.
  CHECK(out.critical_stiffness ==
        Approx(2 * lead.e_star * std::sqrt(2 * storakers_c2(lead.m) * rs * dmax)));
  double prev = fmax;
  for (double d = dmax; d > dp - 1e-7; d -= (dmax - dp) / 20) {
    const auto u = storakers(d, rs, lead, out.state);
    CHECK(u.force <= prev + 1e-12);
    CHECK(u.force >= 0.0);
    CHECK(u.state.delta_max == dmax);
    prev = u.force;
  }
  CHECK(storakers(dp - 1e-9, rs, lead, out.state).force == 0.0);
  CHECK(storakers(dmax, rs, lead, out.state).force == Approx(fmax).epsilon(1e-12));
  const auto further = storakers(1.5 * dmax, rs, lead, out.state);
  CHECK(further.force == Approx(storakers_loading_force(1.5 * dmax, rs, lead.sigma0, lead.m)));
  CHECK(further.state.delta_max == 1.5 * dmax);
}

TEST_CASE("Storakers with cached K(m) and c^2(m) equals the uncached kernel", "[laws][storakers]") {
  const auto cached = with_cache(lead);
  CHECK(cached.prefactor == Approx(storakers_prefactor(4.17)));
  for (double d : {1e-7, 3e-6, 1e-5}) {
    const auto a = storakers(d, 7.5e-5, lead, {}), b = storakers(d, 7.5e-5, cached, {});
    CHECK(a.force == Approx(b.force).epsilon(1e-14));
    CHECK(a.critical_stiffness == Approx(b.critical_stiffness).epsilon(1e-14));
    const StorakersState<double> loaded{1e-5};
    CHECK(storakers(0.9 * 1e-5, 7.5e-5, lead, loaded).force ==
          Approx(storakers(0.9 * 1e-5, 7.5e-5, cached, loaded).force).epsilon(1e-14));
  }
}
