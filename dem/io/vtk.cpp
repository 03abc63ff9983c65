#include "dem/io/vtk.hpp"

#include <fmt/format.h>

#include "dem/io/curve_file.hpp"

namespace densa::io {

void write_vtk_particles(const std::string& path, const std::vector<Eigen::Vector3d>& x,
                         const std::vector<double>& radius, const std::vector<double>& rho_local,
                         const std::string& title) {
  std::string s = "# vtk DataFile Version 3.0\n" + title.substr(0, 250) + "\nASCII\nDATASET POLYDATA\n";
  s += fmt::format("POINTS {} double\n", x.size());
  for (const auto& p : x) s += fmt::format("{:.10g} {:.10g} {:.10g}\n", p.x(), p.y(), p.z());
  s += fmt::format("VERTICES {} {}\n", x.size(), 2 * x.size());
  for (std::size_t i = 0; i < x.size(); ++i) s += fmt::format("1 {}\n", i);
  s += fmt::format("POINT_DATA {}\nSCALARS radius double 1\nLOOKUP_TABLE default\n", x.size());
  for (double r : radius) s += fmt::format("{:.10g}\n", r);
  s += "SCALARS rho_local double 1\nLOOKUP_TABLE default\n";
  for (double r : rho_local) s += fmt::format("{:.10g}\n", r);
  write_text_atomic(path, s);
}

}  // namespace densa::io
