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
//
// The parts, each its own file: fe_model (options, cell geometry), octant_mesh (the mesh and
// the densa-mesh program that makes it with Gmsh), calculix_deck (the input text), ccx_run (the
// solver run and its cache), ccx_dat (the .dat parser and the increments). This file joins
// them and makes the curve.
#include <string>
#include <vector>

#include "dem/io/curve_file.hpp"
#include "dem/io/provenance.hpp"
#include "unitcell/fe/calculix_deck.hpp"
#include "unitcell/fe/ccx_dat.hpp"
#include "unitcell/fe/fe_model.hpp"
#include "unitcell/fe/octant_mesh.hpp"

namespace densa::unitcell::fe {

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

// Meshes (densa-mesh), writes the deck, runs ccx (or reuses a finished run with the same
// inputs, solver version included), parses.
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

}  // namespace densa::unitcell::fe
