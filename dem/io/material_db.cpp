#include "dem/io/material_db.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <toml++/toml.h>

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

}  // namespace densa::io
