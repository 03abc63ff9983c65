#include "fit/reference_curve.hpp"

#include <cmath>
#include <fmt/format.h>

#include "dem/common/error.hpp"

namespace densa::fit {
namespace {

double number_meta(const io::CurveFile& f, const std::string& key, const std::string& name) {
  const auto v = f.find_meta(key);
  if (!v) throw InputError(fmt::format("{}: missing metadata '# {}: ...'", name, key));
  try {
    std::size_t used = 0;
    const double x = std::stod(*v, &used);
    if (used != v->size() || !std::isfinite(x)) throw std::invalid_argument("");
    return x;
  } catch (const std::exception&) {
    throw InputError(fmt::format("{}: metadata '{}' = '{}' is not a number", name, key, *v));
  }
}

std::string text_meta(const io::CurveFile& f, const std::string& key, const std::string& name) {
  const auto v = f.find_meta(key);
  if (!v || v->empty()) throw InputError(fmt::format("{}: missing metadata '# {}: ...'", name, key));
  return *v;
}

std::vector<double> stress_column(const io::CurveFile& f, const std::string& col,
                                  const std::string& name) {
  auto v = f.column(col, name);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] < 0.0)
      throw InputError(fmt::format("{}: data row {}: {} = {} is negative (compression is "
                                   "positive)",
                                   name, i + 1, col, v[i]));
    v[i] *= 1e6;
  }
  return v;
}

}  // namespace

std::string ReferenceCurve::label() const {
  return fmt::format("{} {} {} ({})", material.name, unitcell::lattice_info(lattice).name,
                     std::string(path_name(path)), file);
}

ReferenceCurve reference_from_curve_file(const io::CurveFile& f, const std::string& name) {
  ReferenceCurve c;
  c.file = name;
  c.source = text_meta(f, "source", name);
  c.material.name = text_meta(f, "material", name);
  c.material.sigma0 = number_meta(f, "sigma0_MPa", name) * 1e6;
  c.material.m = number_meta(f, "m", name);
  c.material.young = number_meta(f, "E_GPa", name) * 1e9;
  c.material.poisson = number_meta(f, "nu", name);
  c.material.density = 1.0;  // not used by the unit cell
  c.material.source = c.source;
  try {
    c.material.validate();
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", name, e.what()));
  }
  const std::string lat = text_meta(f, "lattice", name);
  const auto l = unitcell::lattice_from_name(lat);
  if (!l)
    throw InputError(fmt::format("{}: lattice '{}' is not one of: {}", name, lat,
                                 unitcell::lattice_names()));
  c.lattice = *l;
  const std::string path = text_meta(f, "path", name);
  c.path = parse_name(kAxialPathNames, path, name + ": field path");
  c.rho = f.column("rho", name);
  for (std::size_t i = 0; i < c.rho.size(); ++i) {
    if (!(c.rho[i] > 0.0 && c.rho[i] < 1.0))
      throw InputError(fmt::format("{}: data row {}: rho = {} is outside (0, 1)", name, i + 1,
                                   c.rho[i]));
    if (i > 0 && !(c.rho[i] > c.rho[i - 1]))
      throw InputError(fmt::format("{}: data rows {} and {}: rho must increase strictly ({} then "
                                   "{}; unsorted or repeated)",
                                   name, i, i + 1, c.rho[i - 1], c.rho[i]));
  }
  c.szz = stress_column(f, "szz_MPa", name);
  if (f.find_column("sxx_MPa")) c.sxx = stress_column(f, "sxx_MPa", name);
  if (f.find_column("syy_MPa")) c.syy = stress_column(f, "syy_MPa", name);
  if (const auto w = f.find_meta("weight")) c.weight = number_meta(f, "weight", name);
  if (!(c.weight > 0.0))
    throw InputError(fmt::format("{}: weight = {} must be > 0", name, c.weight));
  return c;
}

ReferenceCurve read_reference_curve(const std::string& path) {
  return reference_from_curve_file(io::read_curve_file(path), path);
}

}  // namespace densa::fit
