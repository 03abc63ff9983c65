#pragma once
// The finite-element unit cell that makes reference curves for the fit (Harthong-style):
// one eighth of an elastoplastic sphere (R = 0.15 mm) in a cubic cell, three symmetry planes
// through its centre, each cell face a stiff block driven by displacement, frictionless
// penalty surface-to-surface contact, J2 plasticity with hardening sigma0 eps^(1/m) as a
// *PLASTIC table above linear elasticity, NLGEOM, automatic increments (CalculiX).
//
// Isostatic: the three faces move in equally. Closed die: z moves, the lateral faces stay
// (their reaction is the lateral stress). Full-sphere face force = 4 x the octant reaction;
// stress = force / full face area (current cell); rho = undeformed sphere volume / cell.
// FE model units: mm, N, MPa.
#include <string>
#include <vector>

#include "dem/io/curve_file.hpp"
#include "dem/io/provenance.hpp"
#include "dem/material.hpp"
#include "unitcell/fe/octant_mesh.hpp"
#include "unitcell/strain_path.hpp"

namespace densa::fe {

struct FeOptions {
  Material material;
  unitcell::PathKind path = unitcell::PathKind::isostatic;  // isostatic or die
  double rho_max = 0.97;        // target density; the solver may stop before
  double radius_mm = 0.15;      // sphere radius
  double mesh_fraction = 0.125; // element size / R
  double penalty_factor = 10.0; // contact slope K = factor * E / element size [MPa/mm]
  double block_factor = 1000.0; // block modulus / E
  double initial_increment = 0.002, min_increment = 1e-7, max_increment = 0.01;  // of the step
  int hardening_points = 40;    // rows of the *PLASTIC table
  double max_strain = 5.0;      // last total strain of the table
  int threads = 2;              // CalculiX threads
  std::string work_dir = "fe-work";
  std::string ccx = "ccx";

  void validate() const;  // names the field and the allowed range
  std::string cache_key() const;  // hash of every input that changes the result
};

struct FeIncrement {
  double time;                 // step time in (0, 1]
  double rho;                  // relative density of the cell
  double sxx, syy, szz;        // [Pa], compression positive
  double fx, fy, fz;           // full-sphere face forces [N]
};

struct FeResult {
  std::vector<FeIncrement> increments;
  std::string work_dir, job;
  bool completed = false;      // reached rho_max
  std::string stop_reason;     // last solver message when it stopped early
  double wall_seconds = 0.0;
  std::size_t nodes = 0, elements = 0;
  std::string solver_version;
  bool from_cache = false;
};

// The CalculiX input deck for a mesh (exposed for tests).
std::string calculix_deck(const OctantMesh& mesh, const FeOptions& opt);
// Parses the totals of the *NODE PRINT blocks of a CalculiX .dat file: per time, the total
// reaction force (fx, fy, fz) of each node set.
struct DatTotals {
  double time;
  std::string set;
  double f[3];
};
std::vector<DatTotals> parse_ccx_dat(const std::string& text);

// Meshes, writes the deck, runs ccx (or reuses a finished run with the same inputs), parses.
FeResult run_fe_reference(const FeOptions& opt, bool verbose = true);

// The checks printed with every run: the small-indentation force against Storåkers, and for
// isostatic runs the agreement of the three face forces.
struct FeChecks {
  double storakers_ratio = 0.0, storakers_at = 0.0;  // F_FE / F_Storakers at u/R
  double face_spread = 0.0;                          // max (max - min) / mean of the face forces
};
FeChecks fe_checks(const FeResult& r, const FeOptions& opt);

// The reference curve (curve format) with full provenance.
io::CurveFile fe_curve(const FeResult& r, const FeOptions& opt, const io::Meta& provenance);

}  // namespace densa::fe
