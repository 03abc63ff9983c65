#include "dem/io/material_db.hpp"

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <toml++/toml.h>

#include "dem/common/law_model.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/text_file.hpp"

#include "densa/version.hpp"

namespace densa::io {
namespace {

toml::table parse(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}: {}", path, e.source().begin.line,
                                 std::string(e.description())));
  }
}

}  // namespace

std::string default_materials_path() {
  if (const char* dir = std::getenv("DENSA_DATA_DIR")) return std::string(dir) + "/materials.toml";
  return std::string(kDataDir) + "/materials.toml";
}

std::vector<std::string> material_names(const std::string& path) {
  std::vector<std::string> names;
  for (const auto& [k, v] : parse(path))
    if (v.is_table()) names.emplace_back(k.str());
  return names;
}

Material load_material(const std::string& name, const std::string& path) {
  const toml::table db = parse(path);
  const toml::table* t = db[name].as_table();
  if (!t) {
    std::string known;
    for (const auto& n : material_names(path)) known += (known.empty() ? "" : ", ") + n;
    throw InputError(fmt::format("unknown material '{}' (known in {}: {}; or give --sigma0-MPa, --m, "
                                 "--E-GPa, --nu with --material custom)",
                                 name, path, known));
  }
  auto number = [&](const char* key) {
    const auto v = (*t)[key].value<double>();
    if (!v) throw InputError(fmt::format("{}: material '{}' has no number '{}'", path, name, key));
    return *v;
  };
  Material m;
  m.name = name;
  m.sigma0 = number("sigma0");
  m.m = number("m");
  m.young = number("E");
  m.poisson = number("nu");
  m.density = number("density");
  m.source = (*t)["source"].value_or(std::string("materials file ") + path);
  try {
    m.validate();
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", path, e.what()));
  }
  return m;
}

std::optional<CoeffsFile> load_material_coeffs(const std::string& name, const std::string& path) {
  const toml::table db = parse(path);
  const toml::table* t = db[name]["harthong"].as_table();
  if (!t) return std::nullopt;
  // The table has the coefficients file's layout: read it as one, with that reader's checks.
  std::ostringstream json;
  json << toml::json_formatter{*t};
  return parse_coeffs_text(json.str(), fmt::format("{} [{}.harthong]", path, name));
}

namespace {

// The file's text without the tables [name] and [name.*] (a table runs to the next header).
std::string without_material(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string out, line;
  bool skipping = false;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line[first] == '[') {
      const auto close = line.find(']', first);
      const std::string header = line.substr(first + 1, close == std::string::npos ? 0 : close - first - 1);
      skipping = header == name || header.rfind(name + ".", 0) == 0;
    }
    if (!skipping) out += line + "\n";
  }
  while (out.size() >= 2 && out.substr(out.size() - 2) == "\n\n") out.pop_back();
  return out;
}

std::string quoted(const std::string& s) {
  std::ostringstream o;
  o << toml::value<std::string>(s);
  return o.str();
}

}  // namespace

void check_material_name(const std::string& name, const std::string& what) {
  if (name.empty() || name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") != std::string::npos)
    throw InputError(fmt::format("{} '{}' must be letters, digits, '_' or '-' (a key of the materials file)", what, name));
}

void save_material(const std::string& path, const std::string& name, const Material& m,
                   const CoeffsFile* coeffs) {
  check_material_name(name, "material name");
  m.validate();
  std::string text;
  if (std::filesystem::exists(path)) {
    parse(path);  // a file that is not TOML is not overwritten
    text = without_material(read_text_file(path).value_or(""), name);
    if (!text.empty()) text += "\n";
  } else {
    text = "# Particle materials for densa --materials FILE --material NAME. SI units.\n\n";
  }
  text += fmt::format("[{}]\nsigma0 = {:.17g}  # Pa\nm = {:.17g}\nE = {:.17g}  # Pa\nnu = {:.17g}\n"
                      "density = {:.17g}  # kg/m^3\nsource = {}\n",
                      name, m.sigma0, m.m, m.young, m.poisson, m.density, quoted(m.source));
  if (coeffs) {
    const auto& c = coeffs->coeffs;
    text += fmt::format("\n[{}.harthong]\nh_convention = {}\nparticles = \"{}\"\n", name,
                        quoted(h_convention_name(coeffs->h_convention)),
                        coeffs->volume_conserving ? "volume-conserving" : "rigid");
    if (coeffs->surface_fraction) text += fmt::format("surface_fraction = {:.17g}\n", *coeffs->surface_fraction);
    for (const auto& [k, v] : coeffs->provenance)
      if (k != "h_convention" && k != "particles") text += fmt::format("{} = {}\n", quoted(k), quoted(v));
    text += fmt::format("\n[{}.harthong.coefficients]\na1 = {:.17g}\na2 = {:.17g}\na3 = {:.17g}\n"
                        "b1 = {:.17g}\nb2 = {:.17g}\nrho0 = {:.17g}\np = {:.17g}\n",
                        name, c.a1, c.a2, c.a3, c.b1, c.b2, c.rho0, c.p);
  }
  // Read back before it replaces the file: what the other commands will load.
  const std::string check = path + ".check.part";
  write_text_atomic(check, text);
  try {
    load_material(name, check);
    if (coeffs) load_material_coeffs(name, check);
  } catch (...) {
    std::filesystem::remove(check);
    throw;
  }
  std::filesystem::remove(check);
  write_text_atomic(path, text);
}

}  // namespace densa::io
