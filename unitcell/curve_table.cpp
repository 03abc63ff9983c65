#include "unitcell/curve_table.hpp"

namespace densa::unitcell {

io::CurveFile to_curve_file(const UnitCellCurve<double>& curve) {
  io::CurveFile f;
  f.columns = {"rho", "sxx_MPa", "syy_MPa", "szz_MPa", "p_MPa"};
  for (const auto& l : curve.labels) f.columns.push_back("F_" + l + "_N");
  for (const auto& l : curve.labels) f.columns.push_back("h_" + l + "_over_R");
  const bool grown = curve.volume_conserving;
  if (grown) f.columns.push_back("R_over_R0");
  for (const auto& p : curve.points) {
    std::vector<double> row{p.rho, p.stress[0] * 1e-6, p.stress[1] * 1e-6, p.stress[2] * 1e-6,
                            p.pressure() * 1e-6};
    row.insert(row.end(), p.force.begin(), p.force.end());
    row.insert(row.end(), p.h_over_r.begin(), p.h_over_r.end());
    if (grown) row.push_back(p.free_radius);
    f.rows.push_back(std::move(row));
  }
  return f;
}

}  // namespace densa::unitcell
