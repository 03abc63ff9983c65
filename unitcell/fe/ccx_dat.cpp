#include "unitcell/fe/ccx_dat.hpp"

#include <charconv>
#include <fmt/format.h>
#include <map>
#include <regex>
#include <sstream>

#include "dem/common/error.hpp"

namespace densa::unitcell::fe {

std::vector<DatTotals> parse_ccx_dat(const std::string& text, const std::string& name) {
  // " total force (fx,fy,fz) for set BX and time  0.1000000E+00" then a line of three numbers.
  static const std::regex head(R"(total force \(fx,fy,fz\) for set (\S+) and time\s+(\S+))",
                               std::regex::icase);
  std::vector<DatTotals> out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::smatch m;
    if (!std::regex_search(line, m, head)) continue;
    DatTotals t{};
    t.set = m[1];
    const std::string time = m[2];
    const auto [p, ec] = std::from_chars(time.data(), time.data() + time.size(), t.time);
    if (ec != std::errc{} || p != time.data() + time.size())
      throw InputError(fmt::format("{}, line {}: time '{}' is not a number", name, line_no, time));
    const int head_line = line_no;
    std::string values;
    bool found = false;
    while (std::getline(in, values)) {
      ++line_no;
      if (values.find_first_not_of(" \t\r") != std::string::npos) {
        found = true;
        break;
      }
    }
    std::istringstream v(values);
    if (!found || !(v >> t.f[0] >> t.f[1] >> t.f[2]))
      throw InputError(fmt::format("{}, line {}: no force values after '{}' (line {})", name,
                                   line_no, line, head_line));
    out.push_back(t);
  }
  return out;
}

std::vector<FeIncrement> fe_increments(const std::vector<DatTotals>& totals, const FeOptions& o,
                                       const std::string& name) {
  const auto d = final_displacements(o);
  const double R = o.radius_mm, V = sphere_volume(R);
  std::map<double, FeIncrement> by_time;
  for (const auto& t : totals) {
    const int axis = t.set == "BX" ? 0 : t.set == "BY" ? 1 : t.set == "BZ" ? 2 : -1;
    if (axis < 0)
      throw InputError(fmt::format("{}: node set '{}' at time {} is none of BX, BY, BZ (not a "
                                   "densa fe-reference deck's output)",
                                   name, t.set, t.time));
    auto& inc = by_time[t.time];
    inc.time = t.time;
    // Reaction of the driven back face: minus the force the sphere puts on the octant face.
    (axis == 0 ? inc.fx : axis == 1 ? inc.fy : inc.fz) = -4.0 * t.f[axis];
  }
  std::vector<FeIncrement> out;
  for (auto& [time, inc] : by_time) {
    const double a = amplitude_at(o, time);
    const double L[3] = {2 * (R - a * d[0]), 2 * (R - a * d[1]), 2 * (R - a * d[2])};
    inc.rho = V / (L[0] * L[1] * L[2]);
    // N / mm^2 = MPa -> Pa
    inc.sxx = inc.fx / (L[1] * L[2]) * 1e6;
    inc.syy = inc.fy / (L[0] * L[2]) * 1e6;
    inc.szz = inc.fz / (L[0] * L[1]) * 1e6;
    out.push_back(inc);
  }
  return out;
}

CcxLog scan_ccx_log(const std::string& text) {
  CcxLog c;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("*ERROR") != std::string::npos) c.stop_reason = line;
    if (c.solver_version.empty() && line.find("Version") != std::string::npos)
      c.solver_version = "CalculiX " + line.substr(line.find("Version"));
  }
  return c;
}

}  // namespace densa::unitcell::fe
