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
#include <functional>
#include <optional>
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

// Step time in (0, 1] of the run under way and the seconds since it started (meshing included).
using FeProgress = std::function<void(double step_time, double seconds)>;

// Meshes (densa-mesh), writes the deck, runs ccx (or reuses a finished run with the same
// inputs, solver version included), parses.
FeResult run_fe_reference(const FeOptions& opt, bool verbose = true, const FeProgress& on_step = {});

// A reference curve as densa fe-reference and densa calibrate make it: a run that stops well
// before the last pores close (below min(0.95, rho_max)) is retried with increments four times
// smaller (the contact at the cell's edges is the usual cause), `retries` times; with
// `study_fraction` > 0, a second mesh of that size (coarser) is run with the same options, and
// the largest relative difference of szz between the two above rho 0.6 is the curve's mesh
// uncertainty.
struct FeStudyOptions {
  int retries = 1;
  double study_fraction = 0.0;  // element size / R of the second mesh; 0: no mesh study
};
struct FeStudy {
  FeOptions options;  // as last run (a retry divides max_increment by 4)
  FeResult result;
  std::string retry_note;  // what the retries were for, empty without one
  std::optional<FeResult> coarse;  // the mesh study's run
  double study_fraction = 0.0;
  double mesh_difference = 0.0, mesh_difference_at = 0.0;  // max |szz / szz_coarse - 1|, at rho

  // The mesh study's inputs: the main run's, at the study's size.
  FeOptions coarse_options() const {
    FeOptions c = options;
    c.mesh_fraction = study_fraction;
    return c;
  }
  // Every run of the study came from the FE cache.
  bool from_cache() const { return result.from_cache && (!coarse || coarse->from_cache); }
};
// `on_step` sees every run of the study in turn (main, retries, coarse).
FeStudy run_fe_study(const FeOptions& opt, const FeStudyOptions& study, bool verbose = true,
                     const FeProgress& on_step = {});
// The main run's curve with the retries and the mesh uncertainty in its metadata.
io::CurveFile fe_study_curve(const FeStudy& s, const io::Meta& provenance);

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
