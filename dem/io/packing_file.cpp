#include "dem/io/packing_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>
#include <system_error>
#include <fmt/format.h>
#include <sstream>

#include "dem/common/error.hpp"
#include "dem/io/curve_file.hpp"

namespace densa::io {

Packing parse_packing_text(std::string_view text, const std::string& name, double overlap_tol) {
  Packing p;
  p.source = name;
  bool have_box = false;
  int no = 0;
  // One allocation each, sized by the lines: growing them by doubling copied and touched about
  // twice their final pages (a fresh page costs a fault).
  const auto lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  p.centres.reserve(lines);
  p.radii.reserve(lines);
  // Lines as views of the text; the data lines (all but a few) parsed with from_chars, which
  // is some ten times faster than a stream per line.
  for (std::size_t at = 0; at < text.size();) {
    std::size_t end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line(text.data() + at, end - at);
    at = end + 1;
    ++no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) continue;
    if (line[first] == '#') {
      std::istringstream h(std::string(line.substr(first + 1)));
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
    double v[4];
    const char* c = line.data() + first;
    const char* const stop = line.data() + line.size();
    bool ok = true;
    for (int k = 0; k < 4 && ok; ++k) {
      while (c < stop && (*c == ' ' || *c == '\t' || *c == '\r')) ++c;
      if (c < stop && *c == '+') ++c;  // a stream reads "+1", from_chars does not
      const auto [next, ec] = std::from_chars(c, stop, v[k]);
      ok = ec == std::errc() && (next == stop || *next == ' ' || *next == '\t' || *next == '\r');
      c = next;
    }
    if (!ok)
      throw InputError(fmt::format("{}:{}: expected four numbers 'x y z r', got '{}'", name, no, line));
    const Eigen::Vector3d x(v[0], v[1], v[2]);
    const double r = v[3];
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
    p.validate(overlap_tol);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", name, e.what()));
  }
  return p;
}

Packing read_packing_file(const std::string& path, double overlap_tol) {
  const auto text = TextView::open(path);  // mapped, not copied: a packing can be 100s of MB
  if (!text) throw InputError(fmt::format("{}: cannot open the packing file", path));
  return parse_packing_text(text->text(), path, overlap_tol);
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
