// The engine skips the law of a contact whose spheres are apart when the law's row says
// free_when_open (dem/laws/law.hpp). Every row that says so is held to it here, from the
// registry, so a new row cannot claim it untested: no force, no stiffness, no state change at
// any delta <= 0, whatever the radii and rho.
#include <catch2/catch.hpp>
#include <cstring>

#include "dem/laws/registry.hpp"

using namespace densa::laws;

TEST_CASE("A law that is free when open gives nothing at delta <= 0", "[laws]") {
  int rows = 0;
  for (std::size_t k = 0; k < kLawCount; ++k)
    with_law(LawKind{k}, [&](auto law) {
      using L = decltype(law);
      if constexpr (free_when_open<L>()) {
        ++rows;
        LawInputs<double> in;
        in.sigma0 = 20e6;
        in.m = 4.0;
        in.e_star = 10e9;
        in.coeffs = HarthongCoeffs<double>::from_m(4.0);
        const auto params = L::template mix<double>(in);
        for (double delta : {0.0, -1e-12, -1e-6, -1e-4}) {
          for (double r_star : {1e-5, 1.5e-4}) {
            typename L::template State<double> state{}, before{};
            const auto out = L::evaluate(ContactGeometry<double>{delta, r_star}, 0.7, params, state);
            INFO(L::name << " delta " << delta << " r* " << r_star);
            CHECK(out.force == 0.0);
            CHECK(out.stiffness == 0.0);
            CHECK(out.critical_stiffness == 0.0);
            CHECK(std::memcmp(&state, &before, sizeof state) == 0);
          }
        }
      }
    });
  CHECK(rows >= 2);  // Hertz and Hooke at least
}
