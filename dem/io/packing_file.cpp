#include "dem/io/packing_file.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "dem/common/error.hpp"
#include "dem/io/curve_file.hpp"

namespace densa::io {

Packing parse_packing_text(const std::string& text, const std::string& name) {
  Packing p;
  p.source = name;
  bool have_box = false;
  std::istringstream in(text);
  std::string line;
  int no = 0;
  while (std::getline(in, line)) {
    ++no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    if (line[first] == '#') {
      std::istringstream h(line.substr(first + 1));
      std::string key;
      h >> key;
      if (key == "box:") {
        if (!(h >> p.lo.x() >> p.lo.y() >> p.lo.z() >> p.hi.x() >> p.hi.y() >> p.hi.z()))
          throw InputError(fmt::format("{}:{}: '# box:' needs six numbers xmin ymin zmin xmax ymax "
                                       "zmax",
                                       name, no));
        have_box = true;
      } else if (key == "periodic:") {
        int a, b, c;
        if (!(h >> a >> b >> c))
          throw InputError(fmt::format("{}:{}: '# periodic:' needs three 0/1 flags", name, no));
        p.periodic = {a != 0, b != 0, c != 0};
      } else if (key == "seed:") {
        h >> p.seed;
      }
      continue;
    }
    std::istringstream v(line);
    Eigen::Vector3d x;
    double r;
    std::string extra;
    if (!(v >> x.x() >> x.y() >> x.z() >> r))
      throw InputError(fmt::format("{}:{}: expected four numbers 'x y z r', got '{}'", name, no, line));
    if (!std::isfinite(r) || !x.allFinite())
      throw InputError(fmt::format("{}:{}: non-finite value", name, no));
    if (!(r > 0))
      throw InputError(fmt::format("{}:{}: radius {} must be in (0, inf)", name, no, r));
    p.centres.push_back(x);
    p.radii.push_back(r);
  }
  if (p.centres.empty()) throw InputError(fmt::format("{}: empty packing (no 'x y z r' line)", name));
  if (!have_box) {
    p.lo = p.centres[0];
    p.hi = p.centres[0];
    for (std::size_t i = 0; i < p.centres.size(); ++i) {
      p.lo = p.lo.cwiseMin(p.centres[i] - Eigen::Vector3d::Constant(p.radii[i]));
      p.hi = p.hi.cwiseMax(p.centres[i] + Eigen::Vector3d::Constant(p.radii[i]));
    }
  }
  try {
    p.validate();
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", name, e.what()));
  }
  return p;
}

Packing read_packing_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the packing file", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_packing_text(ss.str(), path);
}

void write_packing_file(const std::string& path, const Packing& p, const Meta& prov) {
  std::string s = "# densa packing\n";
  for (const auto& [k, v] : prov) s += fmt::format("# {}: {}\n", k, v);
  s += fmt::format("# box: {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.lo.x(), p.lo.y(),
                   p.lo.z(), p.hi.x(), p.hi.y(), p.hi.z());
  s += fmt::format("# periodic: {} {} {}\n", int(p.periodic[0]), int(p.periodic[1]), int(p.periodic[2]));
  s += fmt::format("# seed: {}\n# count: {}\n# density: {:.6f}\n# generator: {}\n", p.seed,
                   p.centres.size(), p.density(), p.source);
  s += "# x_m y_m z_m r_m\n";
  for (std::size_t i = 0; i < p.centres.size(); ++i)
    s += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", p.centres[i].x(), p.centres[i].y(),
                     p.centres[i].z(), p.radii[i]);
  write_text_atomic(path, s);
}

}  // namespace densa::io
