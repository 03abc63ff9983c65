#pragma once
// A unit-cell curve as a curve-file table: rho, stresses and pressure in MPa, contact forces in
// N and indentations h/R per contact pair.
#include "dem/io/curve_file.hpp"
#include "unitcell/unit_cell.hpp"

namespace densa::unitcell {

io::CurveFile to_curve_file(const UnitCellCurve<double>& curve);

}  // namespace densa::unitcell
