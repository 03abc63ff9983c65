// Hertz: closed form, effective modulus, finite-difference stiffness, length scaling.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/laws/hertz.hpp"

using namespace densa::laws;

TEST_CASE("Hertz force matches 4/3 E* sqrt(R*) delta^1.5", "[laws][hertz]") {
  const HertzParams<double> p{1.0e10};
  // 4/3 * 1e10 * sqrt(1e-4) * (1e-6)^1.5 = 4/3 * 1e10 * 1e-2 * 1e-9 = 0.1333... N
  CHECK(hertz(1e-6, 1e-4, p).force == Approx(0.4 / 3.0).epsilon(1e-12));
  for (double delta : {1e-9, 3e-7, 2e-6, 1e-5}) {
    const double expected = 4.0 / 3.0 * 1.0e10 * std::sqrt(7.5e-5) * std::pow(delta, 1.5);
    CHECK(hertz(delta, 7.5e-5, p).force == Approx(expected).epsilon(1e-12));
  }
  CHECK(hertz(-1e-6, 1e-4, p).force == 0.0);
  CHECK(hertz(0.0, 1e-4, p).stiffness == 0.0);
}

TEST_CASE("Hertz effective modulus of two equal bodies is E / (2 (1 - nu^2))", "[laws][hertz]") {
  CHECK(effective_modulus(16e9, 0.44, 16e9, 0.44) == Approx(16e9 / (2.0 * (1 - 0.44 * 0.44))));
  // A rigid partner (E -> infinity) leaves E/(1 - nu^2) of the soft body.
  CHECK(effective_modulus(120e9, 0.34, 1e30, 0.3) == Approx(120e9 / (1 - 0.34 * 0.34)));
}

TEST_CASE("Hertz stiffness equals a symmetric finite difference of the force", "[laws][hertz]") {
  const HertzParams<double> p{9.9e9};
  for (double delta : {1e-8, 1e-7, 1e-6, 5e-6}) {
    const double e = delta * 1e-5;
    const double fd = (hertz(delta + e, 1e-4, p).force - hertz(delta - e, 1e-4, p).force) / (2 * e);
    CHECK(hertz(delta, 1e-4, p).stiffness == Approx(fd).epsilon(1e-7));
  }
}

TEST_CASE("Hertz force scales as length^2 at fixed E*", "[laws][hertz]") {
  const HertzParams<double> p{5e9};
  CHECK(hertz(10 * 3e-7, 10 * 1e-4, p).force == Approx(100 * hertz(3e-7, 1e-4, p).force));
}
