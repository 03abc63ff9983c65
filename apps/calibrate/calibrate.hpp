#pragma once
// `densa calibrate`: from a material to a validated Harthong coefficient set in one run.
//
//   1. FE references (unitcell/fe): the SC unit cell on the isostatic and the die path, each
//      with a mesh study (a second, coarser mesh: its difference is the curve's uncertainty);
//      runs already in the FE cache are reused; up to `jobs` solver runs at once;
//   2. the per-material fit (fit/) on both curves;
//   3. the unit-cell check: BCC and FCC lattice blocks in the DEM against the exact unit cell;
//   4. a short DEM check: random packings, both paths, with the fitted law, against the FE;
//   5. the trust table: the fit's error per path and density band against the tolerance (the
//      larger of --tolerance and the curve's mesh uncertainty);
//   6. the report folder and the material with its coefficients in a materials file.
// Every stage after the FE is recorded in OUT/state.json under the text of all its inputs; a
// run started again with the same inputs reuses what is there (an interrupted run resumes).
#include <optional>
#include <string>
#include <vector>

#include "apps/validate/report.hpp"
#include "dem/common/law_model.hpp"
#include "dem/common/material.hpp"
#include "dem/io/provenance.hpp"
#include "fit/fit.hpp"
#include "unitcell/fe/fe_reference.hpp"

namespace densa::apps::calibrate {

struct CalibrateOptions {
  Material material;          // resolved (named or custom, with overrides)
  std::string name;           // its name in the materials file written
  std::string materials_out;  // that file; empty: OUT/materials.toml
  std::string out = "out/calibrate";
  // FE references
  double fe_rho_max = 0.97;
  double mesh_fraction = 1.0 / 6;   // element size / R
  double study_fraction = 0.25;     // the mesh study's (coarser) size
  double max_increment = 0.0;       // 0: the FE default per path
  int retries = 1;
  int jobs = 2;                     // solver runs at once (from 2: the two paths side by side)
  int threads = 1;                  // CalculiX threads per run
  std::string work_dir = "fe-work"; // the FE cache (shared with densa fe-reference)
  std::string mesher;               // densa-mesh; empty: next to the executable
  // fit
  double axial_weight = 1.0, lateral_weight = 0.0;
  bool volume_conserving = false;   // fit (and check) with volume-conserving particles
  int multistart = 4;
  unsigned seed = 1;                // fit restarts and packings (seed, seed + 1, ...)
  // checks
  int seeds = 2;                    // random packings per path
  int count = 32;                   // spheres per packing
  double radius_mm = 0.15, box_mm = 1.0;
  double dem_rho_max = 0.95;        // capped at the densities both FE curves reach
  double strain_per_step = 2e-6;
  double tolerance = 0.05;          // accepted relative stress error of the law
  std::string command_line;

  // InputError naming the option and its range; the material must be one the FE resolves
  // (check_material).
  void validate() const;
};

// Refuses a material the FE unit cell cannot calibrate, with the reason: m <= 1 (no hardening
// table above the elastic line), nu outside (0, 0.5), or E / sigma0 so low that the contact is
// still elastic-plastic when its patch spans one element (docs/physics.md, "Calibration").
void check_material(const Material& m, double mesh_fraction);

struct FeCurve {
  PathKind path{};
  unitcell::fe::FeStudy study;
  std::string file, command;  // the curve in OUT/fe/, and the command that makes it alone
};

struct DemCheck {
  std::string path;  // "isostatic" or "die"
  int seed = 0;
  std::string packing_file, command;
  validate::DemCurve curve;
  std::vector<double> szz_at;  // wall szz [MPa] at CalibrationReport::densities
  long steps = 0, rho_capped_steps = 0;
  double seconds = 0.0;
  bool reused = false;
};

struct TrustRow {
  std::string path, band;
  int count = 0;
  double rms = 0.0, max = 0.0, tolerance = 0.0;
  bool within() const { return max <= tolerance; }
};

struct StageTime {
  std::string stage;
  double seconds = 0.0;
  bool reused = false;
};

struct CalibrationReport {
  CalibrateOptions options;
  io::Meta provenance;
  std::vector<FeCurve> fe;  // isostatic, die
  std::vector<fit::ReferenceCurve> references;
  fit::FitOptions fit_options;
  fit::FitResult fit;
  std::string coeffs_file, fit_command;
  LawOptions law;  // the fitted law
  std::vector<validate::LatticeCheck> lattices;  // bcc, fcc
  std::vector<double> densities;                 // where the DEM meets the FE
  std::vector<double> fe_szz_at[2];              // FE szz [MPa] there, per path
  std::vector<DemCheck> dem;
  std::vector<TrustRow> trust;
  std::string materials_file, materials_command;
  std::vector<StageTime> stages;
  double total_seconds = 0.0;
};

// Runs every stage, writing into options.out as it goes; progress with the time left on
// stderr. Throws InputError (bad options or material), SimulationError (a run went unstable).
CalibrationReport run_calibration(const CalibrateOptions& opt);

// OUT/report.md and its plots (fe.png, fit.png, dem.png).
void write_report(const CalibrationReport& r);

}  // namespace densa::apps::calibrate
