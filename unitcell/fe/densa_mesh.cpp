// densa-mesh: meshes the FE unit cell's sphere octant with Gmsh and writes it as a mesh file
// (octant_mesh.hpp). A program of its own so that densa does not link Gmsh: densa
// fe-reference runs it like it runs ccx.
//
//   densa-mesh --radius 0.15 --size 0.0375 --out octant.mesh
//   densa-mesh --radius 0.15 --size 0.025 --contact-size 0.005 --grading 0.075 --out octant.mesh
//
// --contact-size grades the elements down to that size within --zone (default 0) of the three
// contact points, growing back to --size over the further distance --grading (--contact-size
// and --grading go together, contact < size).
//
// Exit 0: written (atomically); 2: bad arguments; 3: Gmsh failed. Messages go to stderr.
#include <charconv>
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>

#include "dem/common/error.hpp"
#include "unitcell/fe/octant_mesh.hpp"

namespace {

constexpr const char* kUsage =
    "usage: densa-mesh --radius R --size H [--contact-size C [--zone Z] --grading D] --out FILE\n"
    "       (mm; C < H: size C within Z of the contact points, growing to H over D more)\n";

double number(std::string_view name, std::string_view s, bool zero_allowed = false) {
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || p != s.data() + s.size() || !(v > 0 || (zero_allowed && v == 0)))
    throw densa::InputError(std::string(name) + " '" + std::string(s) + "' must be a number " +
                            (zero_allowed ? ">= 0" : "> 0"));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    double radius = 0.0, size = 0.0, contact = 0.0, zone = 0.0, grading = 0.0;
    bool zone_given = false;
    std::string out;
    for (int i = 1; i < argc; ++i) {
      const std::string_view a = argv[i];
      if (a == "-h" || a == "--help") {
        std::fputs(kUsage, stdout);
        return 0;
      }
      if (i + 1 >= argc) throw densa::InputError(std::string(a) + " needs a value");
      const std::string_view v = argv[++i];
      if (a == "--radius") radius = number(a, v);
      else if (a == "--size") size = number(a, v);
      else if (a == "--contact-size") contact = number(a, v);
      else if (a == "--grading") grading = number(a, v);
      else if (a == "--zone") {
        zone = number(a, v, true);
        zone_given = true;
      }
      else if (a == "--out") out = v;
      else throw densa::InputError("unknown option " + std::string(a));
    }
    if (!(radius > 0) || !(size > 0) || out.empty())
      throw densa::InputError("--radius, --size and --out are required");
    if ((contact > 0) != (grading > 0))
      throw densa::InputError("--contact-size and --grading go together");
    if (zone_given && !(contact > 0)) throw densa::InputError("--zone needs --contact-size");
    if (contact > 0 && !(contact < size))
      throw densa::InputError("--contact-size must be smaller than --size");
    densa::unitcell::fe::write_mesh_file(
        out, densa::unitcell::fe::mesh_octant(radius, size, contact, zone, grading));
  } catch (const densa::InputError& e) {
    std::fprintf(stderr, "densa-mesh: error: %s\n%s", e.what(), kUsage);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "densa-mesh: %s\n", e.what());
    return 3;
  }
  return 0;
}
