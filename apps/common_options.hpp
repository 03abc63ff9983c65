#pragma once
// Command-line option groups shared by the subcommands: the only place that parses strings
// into the modules' option structs.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dem/io/provenance.hpp"
#include "dem/common/interpolate.hpp"
#include "dem/common/law_model.hpp"
#include "dem/common/material.hpp"

namespace densa::apps {

struct MaterialArgs {
  std::string name = "lead";
  std::string file;  // empty: the shipped datasets/materials.toml
  std::optional<double> sigma0_mpa, m, e_gpa, nu, density;
};

struct LawArgs {
  std::string law = "harthong";
  std::string coeffs_file;
  std::string coeffs_text;  // or the JSON text of a coefficients file (the Python module's dict)
  std::optional<std::string> h_convention;  // default delta/2, or the coeffs file's
  std::optional<double> rho0;
  double rho_cap = laws::kDefaultRhoCap;
  std::vector<std::string> law_params;  // "name=value", the law's own parameters
  bool volume_conserving = false;
  std::optional<double> surface_fraction;
};

void add_material_options(CLI::App* cmd, MaterialArgs& a);
void add_law_options(CLI::App* cmd, LawArgs& a);

// Resolve to validated module inputs; throw InputError naming the option and allowed range.
Material resolve_material(const MaterialArgs& a);
// With `material`: a Harthong law without --coeffs takes the coefficients the materials file
// holds for that material ([NAME.harthong], written by densa calibrate), when it holds any.
LawOptions resolve_law(const LawArgs& a, const MaterialArgs* material = nullptr);

io::Meta material_meta(const Material& m);

// An FE element size: "R/N" or a fraction of R ("0.125"); InputError naming `option`.
double parse_mesh_size(const std::string& s, const char* option);


}  // namespace densa::apps
