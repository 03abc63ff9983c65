#pragma once
// What `densa validate` found, as plain data: run_validation() fills it, render_markdown() and
// write_outputs() turn it into report.md, plots and CSVs. Stresses in MPa, times in seconds.
#include <optional>
#include <string>
#include <vector>

#include "apps/validate/options.hpp"
#include "dem/engine/engine.hpp"
#include "dem/io/provenance.hpp"
#include "dem/common/law_model.hpp"
#include "dem/common/material.hpp"
#include "fit/fit.hpp"

namespace densa::apps::validate {

// One contact law as the DEM runs it ("storakers", "harthong-published", "harthong-fitted").
struct LawCase {
  std::string name;
  LawOptions law;
};

// A DEM curve as written to its CSV: one entry per measurement.
struct DemCurve {
  std::vector<double> rho, szz_wall, szz, p, coordination, inertial_number;  // szz_wall: mean of the z walls
  std::vector<double> lateral_wall;  // mean of the four x and y walls
};

// Mean, min and max over the seeds whose curve reaches the density (n = how many did).
struct Spread {
  double mean = 0.0, min = 0.0, max = 0.0;
  int n = 0;
};

struct SeedRun {
  int seed = 0;
  std::string packing_file;
  DemCurve curve;
  std::vector<double> szz_at;  // wall szz at ValidationOptions::densities, NaN beyond the curve
  std::vector<double> ratio_at;  // lateral / axial wall stress there
  long steps = 0;
  double seconds = 0.0;
};

struct LawOnPath {
  std::string law;  // LawCase::name
  std::vector<SeedRun> seeds;
  std::vector<Spread> spread;  // per comparison density
  std::vector<Spread> ratio_spread;  // lateral / axial wall stress, per comparison density
  long steps = 0;              // summed over the seeds
  double seconds = 0.0;        // summed over the seeds
};

struct PathComparison {
  std::string path;                // "isostatic" or "die"
  std::size_t reference = 0;       // index into ValidationReport::references
  std::vector<double> fe_szz_at;   // FE szz at the comparison densities, NaN beyond it
  std::vector<double> fe_ratio_at;  // FE (sxx + syy)/2 / szz there (NaN without lateral data)
  std::vector<LawOnPath> laws;     // in the order of ValidationReport::laws
};

// A periodic lattice block compacted isostatically with the fitted law, against the unit cell.
struct LatticeCheck {
  std::string lattice;
  std::size_t spheres = 0;
  long steps = 0;
  double max_deviation = 0.0;  // max |szz_DEM / szz_unitcell - 1|
  double final_density = 0.0;
};

struct LargeLaw {
  std::string law;
  std::vector<double> rho, p;  // the curve, mean Love-Weber stress
  std::vector<double> p_at;    // at LargeRun::densities, NaN beyond the curve
  long steps = 0;
  double seconds = 0.0;
};

struct LargeRun {
  int count = 0;
  std::vector<double> densities{0.8, 0.85, 0.9, 0.95};
  std::vector<LargeLaw> laws;
};

// The die as a press: single-action press cycles (compress to rho_max, unload, release) of
// the seeds' packings with the fitted law and particle friction, per die-wall friction.
struct PressCase {
  double wall_friction = 0.0;
  std::vector<engine::CycleSummary> seeds;
  long steps = 0;
  double seconds = 0.0;
};
struct PressSection {
  std::string law;  // LawCase::name
  double friction = 0.0;
  std::vector<PressCase> cases;  // die-wall friction 0, then ValidationOptions::wall_friction
};

struct ValidationReport {
  ValidationOptions options;  // what was asked (sizes, seeds, densities, out)
  Material material;
  io::Meta provenance;
  std::vector<fit::ReferenceCurve> references;  // every curve given, sort_references() order
  fit::FitOptions fit_options;
  fit::FitResult fit;
  std::string coeffs_file;
  std::vector<LawCase> laws;
  std::vector<PathComparison> paths;  // isostatic, then die
  std::vector<LatticeCheck> lattices;
  std::optional<LargeRun> large;
  std::optional<PressSection> press;
  double total_seconds = 0.0;
};

}  // namespace densa::apps::validate
