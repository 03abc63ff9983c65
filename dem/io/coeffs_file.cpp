#include "dem/io/coeffs_file.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem/error.hpp"

namespace densa::io {

laws::HConvention parse_h_convention(const std::string& s, const std::string& where) {
  if (s == "delta/2" || s == "half") return laws::HConvention::half_overlap;
  if (s == "delta" || s == "full") return laws::HConvention::full_overlap;
  throw InputError(fmt::format("{}: h convention '{}' is not one of: delta/2, delta", where, s));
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
  if (!j.contains("coefficients") || !j["coefficients"].is_object())
    throw InputError(fmt::format("{}: missing object 'coefficients' (a1, a2, a3, b1, b2, rho0)",
                                 name));
  const auto& c = j["coefficients"];
  auto get = [&](const char* key) {
    if (!c.contains(key) || !c[key].is_number())
      throw InputError(fmt::format("{}: coefficients.{} is missing or not a number", name, key));
    const double v = c[key].get<double>();
    if (!std::isfinite(v))
      throw InputError(fmt::format("{}: coefficients.{} is not finite", name, key));
    return v;
  };
  CoeffsFile f;
  f.coeffs = {get("a1"), get("a2"), get("a3"), get("b1"), get("b2"), get("rho0")};
  if (!(f.coeffs.rho0 > 0.0 && f.coeffs.rho0 < 1.0))
    throw InputError(fmt::format("{}: coefficients.rho0 = {} is outside (0, 1)", name,
                                 f.coeffs.rho0));
  if (j.contains("h_convention"))
    f.h_convention = parse_h_convention(j["h_convention"].get<std::string>(), name);
  for (const auto& [k, v] : j.items())
    if (v.is_string()) f.provenance[k] = v.get<std::string>();
  return f;
}

CoeffsFile read_coeffs_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the coefficients file", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_coeffs_text(ss.str(), path);
}

}  // namespace densa::io
