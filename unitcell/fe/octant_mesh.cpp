// The Gmsh-free half of the octant mesh: its volume, the mesh file densa-mesh and densa
// exchange, and running densa-mesh.
#include "unitcell/fe/octant_mesh.hpp"

#include <charconv>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <unistd.h>

#include "dem/common/error.hpp"
#include "dem/io/text_file.hpp"
#include "dem/io/curve_file.hpp"
#include "unitcell/fe/process.hpp"

namespace densa::unitcell::fe {
namespace fs = std::filesystem;
namespace {

constexpr const char* kMagic = "densa octant mesh 1";
constexpr const char* kSymName[3] = {"x", "y", "z"};

// Reads whitespace-separated numbers line by line, naming the file and line on every error.
class MeshReader {
 public:
  MeshReader(const std::string& text, const std::string& name) : in_(text), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}, line {}: {}", name_, line_no_, what));
  }
  // Next line split into fields; fails at the end of the file, expecting `what`.
  std::vector<std::string_view> next(const std::string& what) {
    if (!std::getline(in_, line_)) {
      ++line_no_;
      fail(fmt::format("the file ends where {} was expected", what));
    }
    ++line_no_;
    std::vector<std::string_view> f;
    std::string_view s(line_);
    while (!s.empty()) {
      const auto b = s.find_first_not_of(" \t\r");
      if (b == std::string_view::npos) break;
      s.remove_prefix(b);
      const auto e = s.find_first_of(" \t\r");
      f.push_back(s.substr(0, e));
      s.remove_prefix(e == std::string_view::npos ? s.size() : e);
    }
    return f;
  }
  template <class T>
  T number(std::string_view s, const std::string& what) const {
    T v{};
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || p != s.data() + s.size())
      fail(fmt::format("{} '{}' is not a number", what, s));
    return v;
  }
  // A "<keyword> <count>" section header.
  std::size_t section(const std::string& keyword) {
    const auto f = next("'" + keyword + " <count>'");
    if (f.size() != 2 || f[0] != keyword)
      fail(fmt::format("expected '{} <count>', found '{}'", keyword, line_));
    return number<std::size_t>(f[1], keyword + " count");
  }
  // Exactly n fields on the next line.
  std::vector<std::string_view> fields(std::size_t n, const std::string& what) {
    auto f = next(what);
    if (f.size() != n) fail(fmt::format("{} needs {} values, found {}", what, n, f.size()));
    return f;
  }
  int index(std::string_view s, std::size_t limit, const std::string& what) const {
    const int i = number<int>(s, what);
    if (i < 0 || static_cast<std::size_t>(i) >= limit)
      fail(fmt::format("{} {} is outside [0, {})", what, i, limit));
    return i;
  }
  const std::string& line() const { return line_; }

 private:
  std::istringstream in_;
  std::string name_, line_;
  int line_no_ = 0;
};

double signed_volume(const std::vector<Eigen::Vector3d>& x, const std::array<int, 10>& t) {
  return (x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]).dot(x[t[3]] - x[t[0]]) / 6.0;
}

}  // namespace

double OctantMesh::volume() const {
  double v = 0.0;
  for (const auto& t : tets) v += signed_volume(nodes, t);
  return v;
}

std::string format_mesh_text(const OctantMesh& m) {
  std::string s = fmt::format("{}\nradius {} size {}", kMagic, m.radius, m.mesh_size);
  if (m.contact_size > 0)
    s += fmt::format(" contact {} zone {} grading {}", m.contact_size, m.zone, m.grading);
  s += fmt::format("\nnodes {}\n", m.nodes.size());
  for (const auto& x : m.nodes) s += fmt::format("{} {} {}\n", x.x(), x.y(), x.z());
  s += fmt::format("tets {}\n", m.tets.size());
  for (const auto& t : m.tets)
    s += fmt::format("{} {} {} {} {} {} {} {} {} {}\n", t[0], t[1], t[2], t[3], t[4], t[5], t[6],
                     t[7], t[8], t[9]);
  s += fmt::format("faces {}\n", m.sphere_faces.size());
  for (const auto& [t, f] : m.sphere_faces) s += fmt::format("{} {}\n", t, f);
  for (int a = 0; a < 3; ++a) {
    s += fmt::format("sym{} {}\n", kSymName[a], m.symmetry_nodes[a].size());
    for (const int i : m.symmetry_nodes[a]) s += fmt::format("{}\n", i);
  }
  return s;
}

OctantMesh parse_mesh_text(const std::string& text, const std::string& name) {
  MeshReader r(text, name);
  OctantMesh m;
  r.next("the first line");
  if (r.line() != kMagic)
    r.fail(fmt::format("expected '{}' (a mesh written by densa-mesh), found '{}'", kMagic, r.line()));
  {
    const char* what = "'radius <R> size <h>' (and, graded, 'contact <c> zone <z> grading <d>')";
    const auto f = r.next(what);
    if ((f.size() != 4 && f.size() != 10) || f[0] != "radius" || f[2] != "size" ||
        (f.size() == 10 && (f[4] != "contact" || f[6] != "zone" || f[8] != "grading")))
      r.fail(fmt::format("expected {}, found '{}'", what, r.line()));
    m.radius = r.number<double>(f[1], "radius");
    m.mesh_size = r.number<double>(f[3], "size");
    if (f.size() == 10) {
      m.contact_size = r.number<double>(f[5], "contact size");
      m.zone = r.number<double>(f[7], "contact zone");
      m.grading = r.number<double>(f[9], "grading distance");
      if (!(m.contact_size > 0 && m.zone >= 0 && m.grading > 0))
        r.fail("the contact size and the grading distance must be > 0, the zone >= 0");
    }
  }
  const std::size_t n_nodes = r.section("nodes");
  m.nodes.reserve(n_nodes);
  for (std::size_t i = 0; i < n_nodes; ++i) {
    const auto f = r.fields(3, "a node");
    m.nodes.emplace_back(r.number<double>(f[0], "x"), r.number<double>(f[1], "y"),
                         r.number<double>(f[2], "z"));
  }
  const std::size_t n_tets = r.section("tets");
  m.tets.reserve(n_tets);
  for (std::size_t e = 0; e < n_tets; ++e) {
    const auto f = r.fields(10, "a tetrahedron");
    std::array<int, 10> t{};
    for (int k = 0; k < 10; ++k) t[k] = r.index(f[k], n_nodes, "node index");
    m.tets.push_back(t);
  }
  const std::size_t n_faces = r.section("faces");
  for (std::size_t i = 0; i < n_faces; ++i) {
    const auto f = r.fields(2, "a surface face");
    const int t = r.index(f[0], n_tets, "tetrahedron index");
    const int face = r.number<int>(f[1], "face");
    if (face < 1 || face > 4) r.fail(fmt::format("face {} is not a C3D10 face 1..4", face));
    m.sphere_faces.emplace_back(t, face);
  }
  for (int a = 0; a < 3; ++a) {
    const std::size_t n = r.section(fmt::format("sym{}", kSymName[a]));
    for (std::size_t i = 0; i < n; ++i)
      m.symmetry_nodes[a].push_back(r.index(r.fields(1, "a node index")[0], n_nodes, "node index"));
  }
  if (m.tets.empty() || m.sphere_faces.empty()) r.fail("the mesh has no tetrahedra or no surface");
  return m;
}

void write_mesh_file(const std::string& path, const OctantMesh& mesh) {
  io::write_text_atomic(path, format_mesh_text(mesh));
}

OctantMesh read_mesh_file(const std::string& path) {
  const auto text = io::read_text_file(path);
  if (!text) throw InputError(fmt::format("{}: cannot read the mesh", path));
  return parse_mesh_text(*text, path);
}

std::string default_mesher_path() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw SimulationError(fmt::format("cannot find the running executable (/proc/self/exe): {}",
                                            ec.message()));
  return (self.parent_path() / "densa-mesh").string();
}

OctantMesh mesh_octant_program(const std::string& mesher, double radius, double mesh_size,
                               const std::string& out, double contact_size, double zone,
                               double grading) {
  // Shortest-exact text: the mesher meshes exactly the numbers given here.
  std::vector<std::string> argv{mesher, "--radius", fmt::format("{}", radius), "--size",
                                fmt::format("{}", mesh_size), "--out", out};
  if (contact_size > 0)
    argv.insert(argv.end(), {"--contact-size", fmt::format("{}", contact_size), "--zone",
                             fmt::format("{}", zone), "--grading", fmt::format("{}", grading)});
  const auto r = run_process(argv);
  if (r.spawn_error != 0)
    throw InputError(fmt::format("fe-reference: cannot run the mesher '{}' ({}); it is built and "
                                 "installed next to densa",
                                 mesher, std::strerror(r.spawn_error)));
  if (r.exit_code != 0) {
    std::string msg = r.output;
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
    throw SimulationError(fmt::format("fe-reference: the mesher '{}' failed ({}): {}", mesher,
                                      r.signal ? fmt::format("signal {}", r.signal)
                                               : fmt::format("exit {}", r.exit_code),
                                      msg.empty() ? "no message" : msg));
  }
  return read_mesh_file(out);
}

}  // namespace densa::unitcell::fe
