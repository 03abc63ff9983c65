#include "unitcell/fe/fe_model.hpp"

#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <numbers>

#include "dem/common/error.hpp"

namespace densa::unitcell::fe {

void FeOptions::validate() const {
  material.validate();
  if (!(material.m > 1.0))
    throw InputError(fmt::format("fe-reference: material '{}': m = {} must be > 1: the hardening "
                                 "sigma0 eps^(1/m) meets the elastic line only for m > 1",
                                 material.name, material.m));
  if (path != PathKind::isostatic && path != PathKind::die)
    throw InputError("fe-reference: path must be isostatic or die");
  const double rho_start = std::numbers::pi / 6;
  if (!(rho_max > rho_start && rho_max < 0.995))
    throw InputError(fmt::format("fe-reference: rho-max = {} is outside the allowed range ({:.4f}, "
                                 "0.995): the cell starts at pi/6 and the FE sphere cannot fill "
                                 "it completely",
                                 rho_max, rho_start));
  if (!(radius_mm > 0)) throw InputError("fe-reference: radius must be > 0");
  if (!(mesh_fraction >= 0.02 && mesh_fraction <= 0.5))
    throw InputError(fmt::format("fe-reference: mesh size = {} R is outside [0.02, 0.5] R",
                                 mesh_fraction));
  if (contact_mesh_fraction != 0) {
    if (!(contact_mesh_fraction > 0.01 && contact_mesh_fraction < mesh_fraction))
      throw InputError(fmt::format("fe-reference: --contact-mesh-size = {} R is outside the allowed "
                                   "range (0.01 R, --mesh-size = {} R): it must be finer than the "
                                   "mesh size and coarser than R/100",
                                   contact_mesh_fraction, mesh_fraction));
    if (!(contact_zone >= 0 && contact_zone <= 0.5))
      throw InputError(fmt::format("fe-reference: --contact-zone = {} R is outside [0, 0.5] R (the "
                                   "distance from the contact points kept at --contact-mesh-size)",
                                   contact_zone));
    if (!(contact_grading >= 0.05 && contact_grading <= 1.5))
      throw InputError(fmt::format("fe-reference: --contact-grading = {} R is outside [0.05, 1.5] "
                                   "R (the distance over which the size grows back to --mesh-size)",
                                   contact_grading));
  }
  if (!(penalty_factor > 0 && block_factor >= 10))
    throw InputError("fe-reference: penalty factor must be > 0 and block factor >= 10");
  if (!(min_increment > 0 && min_increment <= initial_increment && initial_increment <= max_increment &&
        max_increment <= 1))
    throw InputError("fe-reference: increments must satisfy 0 < min <= initial <= max <= 1");
  if (hardening_points < 2 || !(max_strain > 0.1))
    throw InputError("fe-reference: hardening table needs >= 2 points up to a strain > 0.1");
  if (threads < 1) throw InputError("fe-reference: threads must be >= 1");
}

// The numbers are written shortest-exact ({}), not to 10 digits: two inputs that differ only
// beyond the 10th digit make different decks, so they must not share a run. The solver's
// version is part of it: another CalculiX may converge differently. The threads are left out, as
// before (a run is reused whatever its thread count). "v4": bump when the deck changes.
// A graded mesh adds "contact_mesh=.. zone=.. grading=.." after mesh=; a uniform one writes the text
// it always did, so the runs already in a cache stay valid.
std::string FeOptions::cache_inputs(const std::string& solver) const {
  const std::string mesh =
      graded() ? fmt::format("{} contact_mesh={} zone={} grading={}", mesh_fraction,
                             contact_mesh_fraction, contact_zone, contact_grading)
               : fmt::format("{}", mesh_fraction);
  return fmt::format(
      "sigma0={} m={} E={} nu={} path={} rho_max={} R={} mesh={} penalty={} block={} "
      "increments={},{},{} hardening={},{} solver={} v4",
      material.sigma0, material.m, material.young, material.poisson,
      path == PathKind::isostatic ? "iso" : "die", rho_max, radius_mm, mesh, penalty_factor,
      block_factor, initial_increment, min_increment, max_increment, hardening_points, max_strain,
      solver);
}

// FNV-1a, 64 bits: the folder name must not depend on the standard library's std::hash.
std::string FeOptions::cache_key(const std::string& solver) const {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : cache_inputs(solver)) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return fmt::format("{:016x}", h);
}

double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

std::array<double, 3> final_displacements(const FeOptions& o) {
  const double R = o.radius_mm, V = sphere_volume(R);
  if (o.path == PathKind::isostatic) {
    const double L = std::cbrt(V / o.rho_max);
    return {R - L / 2, R - L / 2, R - L / 2};
  }
  const double lz = V / (o.rho_max * 4 * R * R);
  return {0.0, 0.0, R - lz / 2};
}

double density_at(const FeOptions& o, double t) {
  return std::numbers::pi / 6 + t * (o.rho_max - std::numbers::pi / 6);
}

double amplitude_at(const FeOptions& o, double t) {
  const double R = o.radius_mm, V = sphere_volume(R), rho = density_at(o, t);
  const auto d = final_displacements(o);
  if (o.path == PathKind::isostatic) return (R - std::cbrt(V / rho) / 2) / d[0];
  return (R - V / (rho * 4 * R * R) / 2) / d[2];
}

}  // namespace densa::unitcell::fe
