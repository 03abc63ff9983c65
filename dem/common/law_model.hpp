#pragma once
// Parameter mixing (YADE's Ip2 stage), the one path from a material and the user's law options
// to the parameters a law kernel reads: the engine, the unit cell and the fit all call
// make_law_model. Plain data; validate() names the field and the allowed range.
#include <algorithm>
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dem/common/error.hpp"
#include "dem/common/names.hpp"
#include "dem/laws/registry.hpp"
#include "dem/common/material.hpp"

namespace densa::inline common {

template <class T>
using LawModel = laws::LawModel<T>;

}  // namespace densa::inline common

namespace densa::laws {
// Spellings of the h convention in options and files (the first of each is the one written).
inline constexpr std::array<Named<HConvention>, 4> kHConventionNames{
    {{"delta/2", HConvention::half_overlap},
     {"delta", HConvention::full_overlap},
     {"half", HConvention::half_overlap},
     {"full", HConvention::full_overlap}}};
}  // namespace densa::laws

namespace densa::inline common {

inline const char* h_convention_name(laws::HConvention c) {
  return name_of(laws::kHConventionNames, c).data();
}

// Refuses Harthong coefficients whose S is negative somewhere in the law's domain (the loading
// force would turn attractive), naming the coefficients and where S fails; `what` says where
// they come from.
inline void check_harthong_coeffs(const laws::HarthongCoeffs<double>& c, double rho_cap,
                                  const std::string& what) {
  const auto s = laws::harthong_s_minimum(c, rho_cap);
  if (s.s >= 0.0) return;
  std::string negative;
  for (auto [name, v] : {std::pair{"a1", c.a1}, {"a2", c.a2}, {"a3", c.a3}})
    if (v < 0.0) negative += (negative.empty() ? "" : ", ") + std::string(name);
  throw InputError(fmt::format(
      "Harthong coefficients ({}) give a negative stiffness S = {:.4g} at rho = {:.4g}, h/R = "
      "{:.4g} (a1 = {:.6g}, a2 = {:.6g}, a3 = {:.6g}, b1 = {:.6g}, b2 = {:.6g}, rho0 = {:.6g}; "
      "negative: {}): the loading force would be attractive; S must be >= 0 for 0 <= h/R <= 1 "
      "and rho <= rho_cap = {}",
      what, s.s, s.rho, s.h_over_r, c.a1, c.a2, c.a3, c.b1, c.b2, c.rho0,
      negative.empty() ? "none, but b1/b2 make the sum negative" : negative, rho_cap));
}

struct LawOptions {
  laws::LawKind kind = laws::kind_of<laws::Harthong>;
  // Harthong coefficients; when empty they come from the published m-formulas of the material.
  std::optional<laws::HarthongCoeffs<double>> coeffs;
  // From an m-family coefficients file: coefficients follow the material's m (rho0 in coeffs).
  std::optional<laws::MFormula<double>> m_formula;
  std::string coeffs_source = "published m-formulas (Harthong et al. 2009)";
  laws::HConvention h_convention = laws::HConvention::half_overlap;
  double rho0 = laws::kDefaultRho0;       // used with the m-formulas; a coeffs file has its own
  double rho_cap = laws::kDefaultRhoCap;  // guard on rho inside S, in (rho0, 1)
  // The law's own parameters (its `parameters` trait), by name; the others keep their default.
  std::vector<std::pair<std::string, double>> parameters;
  // Volume-conserving particles (docs/physics.md): the free radius grows so that each sphere
  // cut by its contact planes keeps its volume; every law then acts on the grown radii.
  bool volume_conserving = false;
  double surface_fraction = 1.0;  // of the cut-off volume that raises the free radius, [0, 1]

  void validate() const {
    const auto specs = law_info(kind).parameters;
    for (const auto& [name, value] : parameters) {
      const auto it = std::find_if(specs.begin(), specs.end(),
                                   [&](const auto& s) { return name == s.name; });
      if (it == specs.end()) {
        std::string allowed;
        for (const auto& s : specs) allowed += (allowed.empty() ? "" : ", ") + std::string(s.name);
        throw InputError(fmt::format("law {} has no parameter '{}' (its parameters: {})",
                                     law_info(kind).name, name, allowed.empty() ? "none" : allowed));
      }
      if (!(value >= it->min && value <= it->max))
        throw InputError(fmt::format("law {} parameter {} = {} is outside the allowed range "
                                     "[{}, {}] {}",
                                     law_info(kind).name, name, value, it->min, it->max, it->unit));
    }
    if (!(rho0 > 0.0 && rho0 < 1.0))
      throw InputError("law option rho0 = " + std::to_string(rho0) + " is outside (0, 1)");
    if (!(rho_cap > 0.0 && rho_cap < 1.0))
      throw InputError("law option rho_cap = " + std::to_string(rho_cap) + " is outside (0, 1)");
    if (!(surface_fraction >= 0.0 && surface_fraction <= 1.0))
      throw InputError(fmt::format("law option surface_fraction = {} is outside [0, 1]", surface_fraction));
    if (coeffs) {
      const auto& c = *coeffs;
      if (!(c.rho0 > 0.0 && c.rho0 < 1.0))
        throw InputError("Harthong coefficient rho0 = " + std::to_string(c.rho0) +
                         " is outside (0, 1)");
      if (!(c.b1 >= 0.0 && c.b2 >= 0.0))
        throw InputError("Harthong coefficients b1, b2 must be >= 0");
      if (!m_formula) check_harthong_coeffs(c, rho_cap, coeffs_source);
    }
  }

  laws::HarthongCoeffs<double> harthong_coeffs(const Material& mat) const {
    if (m_formula) return laws::HarthongCoeffs<double>::from_m(mat.m, *m_formula, coeffs->rho0);
    return coeffs ? *coeffs : laws::HarthongCoeffs<double>::from_m(mat.m, {}, rho0);
  }

  // Provenance lines for output files: the law and every parameter it was mixed to.
  laws::Description describe(const Material& mat, int digits = 8) const;
  // Every input of the law that changes a result, at full precision (the checkpoint key).
  laws::Description key(const Material& mat) const;
};

// What mixing hands the laws, with the Harthong coefficients as given (T: the fit's Jets).
template <class T>
laws::LawInputs<T> law_inputs(const LawOptions& opt, const Material& mat,
                              const laws::HarthongCoeffs<T>& coeffs) {
  return {mat.sigma0, mat.m, laws::effective_modulus(mat.young, mat.poisson, mat.young, mat.poisson),
          coeffs, opt.h_convention, opt.rho_cap, opt.parameters};
}

template <class T>
LawModel<T> make_law_model(const LawOptions& opt, const Material& mat,
                           const laws::HarthongCoeffs<T>& coeffs) {
  return laws::make_model<T>(opt.kind, law_inputs<T>(opt, mat, coeffs));
}

// The coefficients of the options for this material, checked (an m-formula gives them only
// here, once m is known).
inline LawModel<double> make_law_model(const LawOptions& opt, const Material& mat) {
  const auto c = opt.harthong_coeffs(mat);
  if (opt.kind == laws::kind_of<laws::Harthong>)
    check_harthong_coeffs(c, opt.rho_cap,
                          opt.m_formula ? fmt::format("{} for m = {}", opt.coeffs_source, mat.m)
                                        : opt.coeffs_source);
  return make_law_model<double>(opt, mat, c);
}

inline laws::Description LawOptions::describe(const Material& mat, int digits) const {
  laws::Description d{{"law", law_info(kind).name}};
  laws::visit_law<double>(make_law_model(*this, mat), [&](auto law, const auto& p) {
    for (auto& kv : decltype(law)::describe(p, digits)) d.push_back(std::move(kv));
  });
  // The law's own parameters, given or default: in every provenance and checkpoint key.
  const auto inputs = law_inputs<double>(*this, mat, {});
  for (const auto& spec : law_info(kind).parameters)
    d.emplace_back(std::string("parameter.") + spec.name, laws::number(inputs.parameter(spec), digits));
  if (kind == laws::kind_of<laws::Harthong>) d.emplace_back("coefficients_source", coeffs_source);
  d.emplace_back("particles", volume_conserving ? "volume-conserving (free radius of the truncated sphere)"
                                                : "rigid spheres (radius fixed)");
  if (volume_conserving) d.emplace_back("surface_fraction", laws::number(surface_fraction, digits));
  return d;
}

inline laws::Description LawOptions::key(const Material& mat) const {
  laws::Description d = describe(mat, 17);
  // The coefficients' source is a label, not an input.
  std::erase_if(d, [](const auto& kv) { return kv.first == "coefficients_source"; });
  if (kind != laws::kind_of<laws::Harthong>) return d;
  std::string k;
  if (m_formula)
    for (double v : m_formula->k) k += laws::number(v, 17) + " ";
  d.emplace_back("m_formula", m_formula ? k : "published");
  return d;
}

}  // namespace densa::inline common
