#pragma once
// What CalculiX wrote, read back: the .dat totals of the *NODE PRINT blocks, turned into the
// unit cell's increments (rho, stresses, full-sphere forces), and the two facts taken from its
// log (the version line and the last *ERROR).
#include <string>
#include <vector>

#include "unitcell/fe/fe_model.hpp"

namespace densa::unitcell::fe {

// Per time, the total reaction force (fx, fy, fz) of one node set.
struct DatTotals {
  double time;
  std::string set;
  double f[3];
};
// Throws InputError naming `name` and the line when a block is malformed.
std::vector<DatTotals> parse_ccx_dat(const std::string& text,
                                     const std::string& name = "CalculiX .dat");

// One increment per time: the back-face reactions of BX, BY, BZ (x 4 for the full sphere,
// sign turned to compression positive), the cell at that time, stress = force / face area.
// Throws InputError naming `name` when a set other than BX, BY, BZ appears.
std::vector<FeIncrement> fe_increments(const std::vector<DatTotals>& totals, const FeOptions& opt,
                                       const std::string& name = "CalculiX .dat");

struct CcxLog {
  std::string solver_version;  // "CalculiX Version 2.20", empty when not printed
  std::string stop_reason;     // the last *ERROR line, empty when none
};
CcxLog scan_ccx_log(const std::string& text);

}  // namespace densa::unitcell::fe
