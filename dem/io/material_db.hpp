#pragma once
// The materials file (datasets/materials.toml): one table per material.
#include <string>
#include <vector>

#include "dem/common/material.hpp"

namespace densa::io {

// Default location of the shipped materials file (DENSA_DATA_DIR or the source tree).
std::string default_materials_path();

// Loads material `name` from `path`; throws InputError naming the file, the field, or the
// known materials when `name` is missing. The result is validated.
Material load_material(const std::string& name, const std::string& path);
std::vector<std::string> material_names(const std::string& path);

}  // namespace densa::io
