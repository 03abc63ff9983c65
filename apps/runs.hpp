#pragma once
// The front ends' shared runs: the arguments of `densa unitcell`, `pack`, `compact`, `voronoi`
// and `fit` (the CLI's option names and defaults), turned into the modules' option structs and
// their results into curve tables. The command line (cmd_*.cpp) and the Python module
// (apps/python) both fill these structs and call these functions, so that the same inputs give
// the same numbers and the same files.
#include <string>
#include <vector>

#include "apps/common_options.hpp"
#include "dem/engine/engine.hpp"
#include "dem/io/curve_file.hpp"
#include "fit/fit.hpp"

namespace densa::apps {

// ---- densa unitcell
struct UnitcellArgs {
  MaterialArgs material;
  LawArgs law;
  std::string lattice = "sc";
  std::string path = "isostatic";
  std::string strain = "-1,-1,-1";
  double rho_max = 0.95;
  int points = 200;
  double radius_mm = 0.15;
  double rel_tol = 1e-10;
};

struct UnitcellRun {
  io::CurveFile curve;  // the table and its metadata, as `densa unitcell --out` writes it
  Material material;
  LawOptions law;
  std::string path_name;
  bool rho_capped = false;
  double milliseconds = 0.0;  // the unit cell's own time
};

// Resolves the arguments (InputError naming the option), runs the unit cell, builds the curve
// with `provenance` first in its metadata.
UnitcellRun run_unitcell(const UnitcellArgs& a, const io::Meta& provenance);

// ---- densa pack
struct PackArgs {
  int count = 32;
  double radius_mm = 0.15, polydispersity = 0.0, density = 0.0;
  std::string box_mm = "1,1,1";
  bool periodic = false;
  unsigned seed = 1;
};

engine::PackOptions pack_options(const PackArgs& a);

// ---- densa compact
struct CompactArgs {
  std::string packing;  // the file, or how the packing was given (metadata)
  MaterialArgs material;
  LawArgs law;
  std::string path = "isostatic";
  std::string boundary;  // walls | periodic; must match the packing when given
  double rho_max = 0.95;
  double stress_max_mpa = 0.0;
  // Defaults are the engine's.
  double strain_per_step = engine::CompactionOptions{}.strain_per_step;
  double dt_safety = engine::CompactionOptions{}.dt_safety;
  double damping = engine::CompactionOptions{}.local_damping;
  double viscous_damping = engine::CompactionOptions{}.viscous_damping;
  double fixed_dt = engine::CompactionOptions{}.fixed_dt;
  double mass_scale = engine::CompactionOptions{}.mass_scale;
  double skin = engine::CompactionOptions{}.skin;
  double voronoi_displacement = engine::CompactionOptions{}.voronoi_displacement;
  double voronoi_volume = engine::CompactionOptions{}.voronoi_volume;
  int voronoi_every = 0;
  bool no_voronoi_skip = false;
  bool no_voronoi_predict = false;
  std::string voronoi_backend = "voro++";
  bool servo = false;
  bool single_action = false;
  bool cycle = false;
  long hold_steps = 0;
  double release_fraction = engine::CompactionOptions{}.release_fraction;
  long cycle_output_steps = engine::CompactionOptions{}.cycle_output_steps;
  double punch_stress_max_mpa = 0.0;
  double friction = 0.0, wall_friction = 0.0, punch_friction = 0.0;
  double output_drho = 0.005;
  int threads = 1;
  std::string checkpoint;
  double checkpoint_seconds = 60.0;
  bool resume = false;
};

// The engine's options for `packing` (InputError naming the option).
engine::CompactionOptions compaction_options(const CompactArgs& a, const Packing& packing);

// The columns of a compaction curve and one row per measurement.
struct CompactionTable {
  bool periodic = false, cycle = false, friction = false;
  std::vector<std::string> columns() const;
  std::vector<double> row(const engine::Measurement& m) const;
};
CompactionTable compaction_table(const Packing& packing, const engine::CompactionOptions& o);

// The words of the result line: "reached rho_max", "press cycle done", "stopped: <reason>".
std::string compaction_outcome(const engine::CompactionOptions& o, const engine::CompactionResult& r);

// The curve `densa compact --out` writes.
io::CurveFile compaction_curve(const CompactArgs& a, const Packing& packing, const Material& mat,
                               const LawOptions& law, const engine::CompactionOptions& o,
                               const engine::CompactionResult& r, const io::Meta& provenance);

// ---- densa voronoi: the cells table of `packing` (named `packing_name` in the metadata).
struct VoronoiCells {
  io::CurveFile table;
  double total = 0.0;  // sum of the cell volumes [m^3]
};
// backend: a name of voronoi::kBackends.
VoronoiCells voronoi_cells(const Packing& packing, const std::string& packing_name,
                           const io::Meta& provenance, const std::string& backend = "voro++",
                           int threads = 1);

// ---- densa fit
struct FitArgs {
  std::string mode = "per-material";
  std::string solver = "ceres";
  std::string residual = "log";
  std::string loss = "none";
  double loss_scale = 0.05;
  std::string h_convention = "delta/2";
  std::string fix;
  std::string global = "crs2";
  int multistart = 4;
  unsigned seed = 1;
  double stress_floor = 0.01;
  double axial_weight = 1.0, lateral_weight = 0.0;
  bool volume_conserving = false;
  double surface_fraction = 1.0;
  bool fit_surface_fraction = false;
  bool fit_density_exponent = false;
  std::string rho_range = "0,1";
};

fit::FitOptions fit_options(const FitArgs& a);

}  // namespace densa::apps
