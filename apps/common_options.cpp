#include "apps/common_options.hpp"

#include <cmath>
#include <fmt/format.h>
#include <optional>

#include "dem/io/coeffs_file.hpp"
#include "dem/io/material_db.hpp"

namespace densa::apps {

void add_material_options(CLI::App* cmd, MaterialArgs& a) {
  cmd->add_option("--material", a.name,
                  "Material name in the materials file (lead, copper), or 'custom' with all of "
                  "--sigma0-MPa --m --E-GPa --nu")
      ->capture_default_str();
  cmd->add_option("--materials", a.file, "Materials file (default: datasets/materials.toml)");
  cmd->add_option("--sigma0-MPa", a.sigma0_mpa, "Hardening stress sigma0 [MPa] (overrides)");
  cmd->add_option("--m", a.m, "Hardening exponent m, sigma = sigma0 eps^(1/m) (overrides)");
  cmd->add_option("--E-GPa", a.e_gpa, "Young's modulus [GPa] (overrides)");
  cmd->add_option("--nu", a.nu, "Poisson's ratio (overrides)");
  cmd->add_option("--density", a.density, "Mass density [kg/m^3] (overrides)");
}

void add_law_options(CLI::App* cmd, LawArgs& a) {
  cmd->add_option("--law", a.law, "Contact law: " + laws::law_names())->capture_default_str();
  cmd->add_option("--coeffs", a.coeffs_file,
                  "Harthong coefficients file (JSON from `densa fit`); default: the published "
                  "m-formulas");
  cmd->add_option("--h-convention", a.h_convention,
                  "Harthong indentation: delta/2 (default, FE cell face) or delta");
  cmd->add_option("--rho0", a.rho0, "Harthong reference solid fraction in (0,1) (default 0.52)");
  cmd->add_option("--rho-cap", a.rho_cap, "Guard on rho inside the Harthong stiffness, in (0,1)")
      ->capture_default_str();
  std::string own;
  for (std::size_t i = 0; i < laws::kLawCount; ++i)
    for (const auto& p : laws::law_info(laws::LawKind{i}).parameters)
      own += fmt::format("; {} {} [{}]: {}", laws::law_info(laws::LawKind{i}).name, p.name, p.unit, p.help);
  cmd->add_option("--law-param", a.law_params, "A law's own parameter, name=value (repeatable)" + own);
  cmd->add_flag("--volume-conserving", a.volume_conserving,
                "Volume-conserving particles: each free radius grows so that the sphere cut by "
                "its contact planes keeps its volume (docs/physics.md)");
  cmd->add_option("--surface-fraction", a.surface_fraction,
                  "With --volume-conserving: the fraction of the cut-off volume that raises the "
                  "free radius, in [0, 1] (default 1, or the coefficients file's)");
}

Material resolve_material(const MaterialArgs& a) {
  Material m;
  const bool custom = a.name == "custom";
  if (custom) {
    if (!a.sigma0_mpa || !a.m || !a.e_gpa || !a.nu)
      throw InputError("--material custom needs all of --sigma0-MPa, --m, --E-GPa, --nu "
                       "(and --density for the DEM)");
    m.name = "custom";
    m.density = 8000.0;
    m.source = "command line";
  } else {
    m = io::load_material(a.name, a.file.empty() ? io::default_materials_path() : a.file);
  }
  bool changed = false;
  auto set = [&](const std::optional<double>& v, double& field, double scale) {
    if (v) {
      field = *v * scale;
      changed = true;
    }
  };
  set(a.sigma0_mpa, m.sigma0, 1e6);
  set(a.m, m.m, 1.0);
  set(a.e_gpa, m.young, 1e9);
  set(a.nu, m.poisson, 1.0);
  set(a.density, m.density, 1.0);
  if (changed && !custom) {
    m.name += " (modified on the command line)";
    m.source += "; overridden on the command line";
  }
  m.validate();
  return m;
}

LawOptions resolve_law(const LawArgs& a, const MaterialArgs* material) {
  LawOptions o;
  const auto kind = laws::law_from_name(a.law);
  if (!kind)
    throw InputError(fmt::format("--law: unknown law '{}' (allowed: {})", a.law, laws::law_names()));
  o.kind = *kind;
  if (a.h_convention) o.h_convention = io::parse_h_convention(*a.h_convention, "--h-convention");
  if (a.rho0) {
    if (!(*a.rho0 > 0.0 && *a.rho0 < 1.0))
      throw InputError(fmt::format("--rho0 = {} is outside the allowed range (0, 1)", *a.rho0));
    o.rho0 = *a.rho0;
  }
  if (!(a.rho_cap > 0.0 && a.rho_cap < 1.0))
    throw InputError(fmt::format("--rho-cap = {} is outside the allowed range (0, 1)", a.rho_cap));
  o.rho_cap = a.rho_cap;
  o.volume_conserving = a.volume_conserving;
  if (a.surface_fraction) {
    if (!a.volume_conserving) throw InputError("--surface-fraction needs --volume-conserving");
    if (!(*a.surface_fraction >= 0.0 && *a.surface_fraction <= 1.0))
      throw InputError(fmt::format("--surface-fraction = {} is outside the allowed range [0, 1]",
                                   *a.surface_fraction));
    o.surface_fraction = *a.surface_fraction;
  }
  for (const auto& item : a.law_params) {
    const auto eq = item.find('=');
    double value = 0.0;
    std::size_t used = 0;
    bool ok = eq != std::string::npos && eq > 0;
    if (ok) try {
        value = std::stod(item.substr(eq + 1), &used);
        ok = used == item.size() - eq - 1;
      } catch (const std::exception&) {
        ok = false;
      }
    if (!ok)
      throw InputError(fmt::format("--law-param '{}' must be name=number", item));
    o.parameters.emplace_back(item.substr(0, eq), value);
  }
  std::optional<io::CoeffsFile> file;
  std::string where;  // the file (and table) the coefficients come from
  if (!a.coeffs_file.empty() || !a.coeffs_text.empty()) {
    if (o.kind != laws::kind_of<laws::Harthong>)
      throw InputError("--coeffs applies to --law harthong only");
    where = a.coeffs_file.empty() ? "the coefficients given" : a.coeffs_file;
    file = a.coeffs_file.empty() ? io::parse_coeffs_text(a.coeffs_text, where) : io::read_coeffs_file(a.coeffs_file);
  } else if (material && o.kind == laws::kind_of<laws::Harthong> && material->name != "custom") {
    // A material calibrated by densa calibrate carries its own coefficients.
    const std::string path = material->file.empty() ? io::default_materials_path() : material->file;
    file = io::load_material_coeffs(material->name, path);
    where = fmt::format("{} [{}.harthong]", path, material->name);
  }
  if (file) {
    const auto& f = *file;
    o.coeffs = f.coeffs;
    o.m_formula = f.m_formula;
    if (a.rho0) o.coeffs->rho0 = *a.rho0;
    if (a.h_convention && o.h_convention != f.h_convention)
      throw InputError(fmt::format("--h-convention {} contradicts {}, fitted with h = {}",
                                   *a.h_convention, where, h_convention_name(f.h_convention)));
    o.h_convention = f.h_convention;
    o.coeffs_source = !a.coeffs_file.empty() ? "file " + where
                      : !a.coeffs_text.empty() ? where : "materials file " + where;
    // Coefficients fitted with volume-conserving particles hold only with them (and back).
    if (a.volume_conserving != f.volume_conserving)
      throw InputError(fmt::format("{} was fitted with {} particles: {} --volume-conserving", where,
                                   f.volume_conserving ? "volume-conserving" : "rigid",
                                   f.volume_conserving ? "add" : "drop"));
    if (f.surface_fraction) {
      if (a.surface_fraction && *a.surface_fraction != *f.surface_fraction)
        throw InputError(fmt::format("--surface-fraction {} contradicts {}, fitted with {}",
                                     *a.surface_fraction, where, *f.surface_fraction));
      o.surface_fraction = *f.surface_fraction;
    }
  }
  o.validate();
  return o;
}

io::Meta material_meta(const Material& m) {
  return {{"material", m.name},
          {"sigma0_MPa", fmt::format("{}", m.sigma0 * 1e-6)},
          {"m", fmt::format("{}", m.m)},
          {"E_GPa", fmt::format("{}", m.young * 1e-9)},
          {"nu", fmt::format("{}", m.poisson)},
          {"material_source", m.source}};
}

}  // namespace densa::apps

namespace densa::apps {

double parse_mesh_size(const std::string& s, const char* option) {
  try {
    if (s.rfind("R/", 0) == 0) return 1.0 / std::stod(s.substr(2));
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  throw InputError(fmt::format("{} '{}' must be 'R/N' or a fraction of R such as 0.125", option, s));
}



}  // namespace densa::apps
