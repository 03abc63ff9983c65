#include "apps/validate/options.hpp"

#include <cmath>
#include <fmt/format.h>

#include "dem/common/error.hpp"

namespace densa::apps::validate {
namespace {

void require(bool ok, const char* field, double value, const char* range) {
  if (!ok)
    throw InputError(fmt::format("validate: {} = {} is outside the allowed range {}", field, value, range));
}

}  // namespace

void ValidationOptions::validate() const {
  material.validate();
  if (reference_material.empty())
    throw InputError("validate: reference_material (--material) is empty: the FE references "
                     "are chosen by it");
  require(seeds >= 1, "--seeds", seeds, "[1, inf)");
  require(count >= 1, "--count", count, "[1, inf)");
  require(std::isfinite(radius_mm) && radius_mm > 0, "--radius-mm", radius_mm, "(0, inf)");
  require(std::isfinite(box_mm) && box_mm > 0, "--box-mm", box_mm, "(0, inf)");
  require(large >= 0, "--large", large, "[0, inf) (0: no large run)");
  require(rho_max > 0 && rho_max < 1, "--rho-max", rho_max, "(0, 1)");
  require(strain_per_step > 0 && strain_per_step < 0.1, "--strain-per-step", strain_per_step,
          "(0, 0.1)");
  require(friction >= 0 && friction <= 2, "--friction", friction, "[0, 2]");
  require(wall_friction > 0 && wall_friction <= 2, "--wall-friction", wall_friction, "(0, 2]");
  if (densities.empty()) throw InputError("validate: densities is empty (comparison densities)");
  for (std::size_t k = 0; k < densities.size(); ++k) {
    require(densities[k] > 0 && densities[k] < 1, "densities[k]", densities[k], "(0, 1)");
    if (k > 0 && !(densities[k] > densities[k - 1]))
      throw InputError(fmt::format("validate: densities must increase ({} then {})",
                                   densities[k - 1], densities[k]));
  }
  if (out.empty()) throw InputError("validate: --out is empty (the report folder)");
}

}  // namespace densa::apps::validate
