#include "dem/io/coeffs_file.hpp"

#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dem/common/error.hpp"
#include "dem/common/law_model.hpp"
#include "dem/io/text_file.hpp"

namespace densa::io {

laws::HConvention parse_h_convention(const std::string& s, const std::string& where) {
  return parse_name(laws::kHConventionNames, s, where);
}

CoeffsFile parse_coeffs_text(const std::string& text, const std::string& name) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(fmt::format("{}: not valid JSON ({})", name, e.what()));
  }
  if (!j.is_object()) throw InputError(fmt::format("{}: expected a JSON object", name));
  if (j.contains("law") && j["law"] != "harthong")
    throw InputError(fmt::format("{}: law is '{}', only harthong coefficient files are read",
                                 name, j["law"].dump()));
  auto number = [&](const nlohmann::json& obj, const char* group, const std::string& key) {
    if (!obj.contains(key) || !obj[key].is_number())
      throw InputError(fmt::format("{}: {}.{} is missing or not a number", name, group, key));
    const double v = obj[key].get<double>();
    if (!std::isfinite(v))
      throw InputError(fmt::format("{}: {}.{} is not finite", name, group, key));
    return v;
  };
  CoeffsFile f;
  if (j.contains("m_formula")) {
    const auto& mf = j["m_formula"];
    if (!mf.is_object())
      throw InputError(fmt::format("{}: m_formula must be an object (k0..k9, rho0)", name));
    laws::MFormula<double> formula;
    for (int i = 0; i < 10; ++i) formula.k[i] = number(mf, "m_formula", fmt::format("k{}", i));
    f.m_formula = formula;
    f.coeffs.rho0 = number(mf, "m_formula", "rho0");
  } else {
    if (!j.contains("coefficients") || !j["coefficients"].is_object())
      throw InputError(fmt::format("{}: missing object 'coefficients' (a1, a2, a3, b1, b2, rho0) "
                                   "or 'm_formula'",
                                   name));
    const auto& c = j["coefficients"];
    f.coeffs = {number(c, "coefficients", "a1"), number(c, "coefficients", "a2"),
                number(c, "coefficients", "a3"), number(c, "coefficients", "b1"),
                number(c, "coefficients", "b2"), number(c, "coefficients", "rho0")};
    if (c.contains("p")) {
      f.coeffs.p = number(c, "coefficients", "p");
      if (!(f.coeffs.p > 0.0 && f.coeffs.p <= 10.0))
        throw InputError(fmt::format("{}: coefficients.p = {} is outside (0, 10]", name, f.coeffs.p));
    }
  }
  if (!(f.coeffs.rho0 > 0.0 && f.coeffs.rho0 < 1.0))
    throw InputError(fmt::format("{}: rho0 = {} is outside (0, 1)", name, f.coeffs.rho0));
  if (j.contains("h_convention"))
    f.h_convention = parse_h_convention(j["h_convention"].get<std::string>(), name + ": field h_convention");
  if (j.contains("particles")) {
    const auto p = j["particles"].is_string() ? j["particles"].get<std::string>() : "";
    if (p != "rigid" && p != "volume-conserving")
      throw InputError(fmt::format("{}: field particles must be \"rigid\" or \"volume-conserving\"", name));
    f.volume_conserving = p == "volume-conserving";
  }
  if (j.contains("surface_fraction")) {
    const auto& v = j["surface_fraction"];
    if (!v.is_number() || !(v.get<double>() >= 0.0 && v.get<double>() <= 1.0))
      throw InputError(fmt::format("{}: field surface_fraction must be a number in [0, 1]", name));
    f.surface_fraction = v.get<double>();
  }
  for (const auto& [k, v] : j.items())
    if (v.is_string()) f.provenance[k] = v.get<std::string>();
  return f;
}

CoeffsFile read_coeffs_file(const std::string& path) {
  const auto text = read_text_file(path);
  if (!text) throw InputError(fmt::format("{}: cannot open the coefficients file", path));
  return parse_coeffs_text(*text, path);
}

}  // namespace densa::io
