// Reference curves: validation with clear errors naming the file and the field.
#include <catch2/catch.hpp>

#include "dem/common/error.hpp"
#include "fit/reference_curve.hpp"

using namespace densa;

namespace {
const std::string kMeta =
    "# material: lead\n# sigma0_MPa: 20.5\n# m: 4.17\n# E_GPa: 16\n# nu: 0.44\n"
    "# lattice: sc\n# path: isostatic\n# source: test\n";

std::string error_of(const std::string& text) {
  try {
    fit::reference_from_curve_file(io::parse_curve_text(text, "ref.csv"), "ref.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST_CASE("A well-formed reference curve is read in SI units", "[fit][dataset]") {
  const auto c = fit::reference_from_curve_file(
      io::parse_curve_text(kMeta + "rho,szz_MPa\n0.55,1.5\n0.6,3\n", "ref.csv"), "ref.csv");
  CHECK(c.material.sigma0 == Approx(20.5e6));
  CHECK(c.material.young == Approx(16e9));
  CHECK(c.szz[1] == Approx(3e6));
  CHECK(c.path == PathKind::isostatic);
}

TEST_CASE("Bad reference curves give clear errors", "[fit][dataset]") {
  CHECK_THAT(error_of(kMeta + "rho,szz_MPa\n0.6,1\n0.55,2\n"),
             Catch::Contains("rho must increase strictly") && Catch::Contains("unsorted or repeated"));
  CHECK_THAT(error_of(kMeta + "rho,szz_MPa\n0.6,1\n0.6,2\n"), Catch::Contains("rho must increase"));
  CHECK_THAT(error_of(kMeta + "rho,szz_MPa\n0.6,-1\n"), Catch::Contains("is negative"));
  CHECK_THAT(error_of(kMeta + "rho,szz_MPa\n0.6,nan\n"), Catch::Contains("not a finite number"));
  CHECK_THAT(error_of(kMeta + "rho,sxx_MPa\n0.6,1\n"), Catch::Contains("no column 'szz_MPa'"));
  CHECK_THAT(error_of("# material: lead\nrho,szz_MPa\n0.6,1\n"),
             Catch::Contains("missing metadata '# source"));
  std::string shear = kMeta;
  shear.replace(shear.find("isostatic"), 9, "shear");
  CHECK_THAT(error_of(shear + "rho,szz_MPa\n0.6,1\n"),
             Catch::Contains("field path: unknown value 'shear' (allowed: isostatic, die)"));
  std::string bad_m = kMeta;
  bad_m.replace(bad_m.find("4.17"), 4, "0.5");
  CHECK_THAT(error_of(bad_m + "rho,szz_MPa\n0.6,1\n"), Catch::Contains("m = 0.5"));
  CHECK_THAT(error_of(kMeta + "rho,szz_MPa\n1.2,1\n"), Catch::Contains("outside (0, 1)"));
}
