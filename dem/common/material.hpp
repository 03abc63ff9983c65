#pragma once
// A particle material: plain data with a validate() naming the bad field and its allowed range.
#include <cmath>
#include <string>

#include "dem/common/error.hpp"

namespace densa::inline common {

struct Material {
  std::string name;         // e.g. "lead"
  double sigma0 = 0.0;      // hardening stress sigma0 in sigma = sigma0 eps^(1/m) [Pa]
  double m = 0.0;           // hardening exponent, > 1 (1/m in (0, 1))
  double young = 0.0;       // Young's modulus E [Pa]
  double poisson = 0.0;     // Poisson's ratio nu, in (-1, 0.5)
  double density = 0.0;     // mass density [kg/m^3], for the DEM's inertia
  std::string source;       // where the values come from

  void validate() const {
    auto bad = [&](const char* field, double v, const char* range) {
      throw InputError("material '" + name + "': " + field + " = " + std::to_string(v) +
                       " is outside the allowed range " + range);
    };
    if (!(std::isfinite(sigma0) && sigma0 > 0)) bad("sigma0", sigma0, "(0, inf) Pa");
    if (!(std::isfinite(m) && m >= 1.0)) bad("m", m, "[1, inf)");
    if (!(std::isfinite(young) && young > 0)) bad("E", young, "(0, inf) Pa");
    if (!(std::isfinite(poisson) && poisson > -1.0 && poisson < 0.5)) bad("nu", poisson, "(-1, 0.5)");
    if (!(std::isfinite(density) && density > 0)) bad("density", density, "(0, inf) kg/m^3");
  }

  // E/(1 - nu^2): the plane-strain modulus of one body.
  double plane_strain_modulus() const { return young / (1.0 - poisson * poisson); }
};

}  // namespace densa::inline common
