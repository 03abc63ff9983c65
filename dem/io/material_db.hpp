#pragma once
// The materials file (datasets/materials.toml): one table per material.
#include <optional>
#include <string>
#include <vector>

#include "dem/common/material.hpp"
#include "dem/io/coeffs_file.hpp"

namespace densa::io {

// Default location of the shipped materials file (DENSA_DATA_DIR or the source tree).
std::string default_materials_path();

// Loads material `name` from `path`; throws InputError naming the file, the field, or the
// known materials when `name` is missing. The result is validated.
Material load_material(const std::string& name, const std::string& path);
std::vector<std::string> material_names(const std::string& path);

// A material's own Harthong coefficients, the table [NAME.harthong] that densa calibrate writes
// (h_convention, particles, surface_fraction, source, and [NAME.harthong.coefficients] with a1
// a2 a3 b1 b2 rho0 p): the fields and checks of a coefficients file (coeffs_file.hpp), errors
// naming the file and the table. nullopt when the material has none.
std::optional<CoeffsFile> load_material_coeffs(const std::string& name, const std::string& path);

// Throws InputError unless `name` can name a material table: letters, digits, '_' or '-' (a
// TOML bare key); `what` names it in the message (an option, or "material name").
void check_material_name(const std::string& name, const std::string& what);

// Adds material `name` (and its coefficients, when given) to the materials file `path`, or
// replaces the tables of that name there; the file's other text is kept as it is. Created when
// missing; written atomically, and read back before it replaces the old file.
void save_material(const std::string& path, const std::string& name, const Material& m,
                   const CoeffsFile* coeffs);

}  // namespace densa::io
