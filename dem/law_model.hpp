#pragma once
// Parameter mixing (YADE's Ip2 stage): from a material and the user's law options to the
// parameters a law kernel reads. Plain data; validate() names the field and the allowed range.
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "dem/error.hpp"
#include "dem/laws/harthong.hpp"
#include "dem/laws/hertz.hpp"
#include "dem/laws/law_table.hpp"
#include "dem/laws/storakers.hpp"
#include "dem/material.hpp"

namespace densa {

template <class T>
using LawModel =
    std::variant<laws::HertzParams<T>, laws::StorakersParams<T>, laws::HarthongParams<T>>;

inline const char* h_convention_name(laws::HConvention c) {
  return c == laws::HConvention::half_overlap ? "delta/2" : "delta";
}

struct LawOptions {
  laws::LawKind kind = laws::LawKind::harthong;
  // Harthong coefficients; when empty they come from the published m-formulas of the material.
  std::optional<laws::HarthongCoeffs<double>> coeffs;
  // From an m-family coefficients file: coefficients follow the material's m (rho0 in coeffs).
  std::optional<laws::MFormula<double>> m_formula;
  std::string coeffs_source = "published m-formulas (Harthong et al. 2009)";
  laws::HConvention h_convention = laws::HConvention::half_overlap;
  double rho0 = laws::kDefaultRho0;       // used with the m-formulas; a coeffs file has its own
  double rho_cap = laws::kDefaultRhoCap;  // guard on rho inside S, in (rho0, 1)

  void validate() const {
    if (!(rho0 > 0.0 && rho0 < 1.0))
      throw InputError("law option rho0 = " + std::to_string(rho0) + " is outside (0, 1)");
    if (!(rho_cap > 0.0 && rho_cap < 1.0))
      throw InputError("law option rho_cap = " + std::to_string(rho_cap) + " is outside (0, 1)");
    if (coeffs) {
      const auto& c = *coeffs;
      if (!(c.rho0 > 0.0 && c.rho0 < 1.0))
        throw InputError("Harthong coefficient rho0 = " + std::to_string(c.rho0) +
                         " is outside (0, 1)");
      if (!(c.b1 >= 0.0 && c.b2 >= 0.0))
        throw InputError("Harthong coefficients b1, b2 must be >= 0");
    }
  }

  laws::HarthongCoeffs<double> harthong_coeffs(const Material& mat) const {
    if (m_formula) return laws::HarthongCoeffs<double>::from_m(mat.m, *m_formula, coeffs->rho0);
    return coeffs ? *coeffs : laws::HarthongCoeffs<double>::from_m(mat.m, {}, rho0);
  }

  // Provenance lines for output files: law, coefficients, h convention, rho0.
  std::vector<std::pair<std::string, std::string>> describe(const Material& mat) const {
    std::vector<std::pair<std::string, std::string>> d;
    d.emplace_back("law", std::string(laws::law_info(kind).name));
    if (kind == laws::LawKind::harthong) {
      const auto c = harthong_coeffs(mat);
      char buf[256];
      std::snprintf(buf, sizeof buf, "a1=%.8g a2=%.8g a3=%.8g b1=%.8g b2=%.8g rho0=%.8g", c.a1,
                    c.a2, c.a3, c.b1, c.b2, c.rho0);
      d.emplace_back("coefficients", buf);
      d.emplace_back("coefficients_source", coeffs_source);
      d.emplace_back("h_convention", h_convention_name(h_convention));
      d.emplace_back("rho0", std::to_string(c.rho0));
      d.emplace_back("rho_cap", std::to_string(rho_cap));
      d.emplace_back("unloading", "linear elastic, k = 2 E* sqrt(2 R* delta_max)");
    } else if (kind == laws::LawKind::storakers) {
      d.emplace_back("coefficients", "K(m)=" + std::to_string(laws::storakers_prefactor(mat.m)));
      d.emplace_back("unloading", "Hertzian elastic (Mesarovic & Johnson 2000)");
    }
    return d;
  }
};

// Equal materials on both sides (the paper's case); walls are the mirror image.
template <class T>
LawModel<T> make_law_model(const LawOptions& opt, const Material& mat,
                           const laws::HarthongCoeffs<T>& coeffs) {
  const T e_star = T(laws::effective_modulus(mat.young, mat.poisson, mat.young, mat.poisson));
  switch (opt.kind) {
    case laws::LawKind::hertz:
      return laws::HertzParams<T>{e_star};
    case laws::LawKind::storakers:
      return laws::with_cache(laws::StorakersParams<T>{T(mat.sigma0), T(mat.m), e_star});
    case laws::LawKind::harthong:
      break;
  }
  return laws::HarthongParams<T>{coeffs, T(mat.sigma0), e_star, opt.h_convention, opt.rho_cap};
}

inline LawModel<double> make_law_model(const LawOptions& opt, const Material& mat) {
  return make_law_model<double>(opt, mat, opt.harthong_coeffs(mat));
}

}  // namespace densa
