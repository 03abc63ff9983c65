#include "unitcell/unit_cell.hpp"

#include <fmt/format.h>

namespace densa::unitcell {

void UnitCellOptions::validate() const {
  if (!(std::isfinite(radius) && radius > 0.0))
    throw InputError(fmt::format("unit cell: radius = {} must be in (0, inf) m", radius));
  if (!(rel_tol > 0.0 && rel_tol < 1e-2))
    throw InputError(fmt::format("unit cell: rel_tol = {} must be in (0, 0.01)", rel_tol));
  if (max_depth < 1 || max_depth > 60)
    throw InputError(fmt::format("unit cell: max_depth = {} must be in [1, 60]", max_depth));
}

template UnitCellCurve<double> compact<double>(const UnitCellOptions&, const StrainPath&,
                                               const LawModel<double>&, FreeRadiusCache*);

}  // namespace densa::unitcell
