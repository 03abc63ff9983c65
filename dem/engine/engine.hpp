#pragma once
// The DEM engine: quasi-static compaction of a sphere packing between rigid walls or in a
// periodic cell, with the normal laws of dem/laws/ and, optionally, Coulomb friction.
//
// One step, in order (engine.cpp, class Compaction: one member function per stage):
//   1. neighbours (neighbours.hpp): rebuilt only when a particle, the walls or the cell moved
//      more than half the skin since the last build (pairs kept with their history);
//   1b. free radii of volume-conserving particles (LawOptions::volume_conserving only): each
//      from its contact planes so that the cut sphere keeps its volume (truncated_sphere.hpp);
//   2. local solid fraction (local_density.hpp): power-Voronoi cells, only for a law that
//      reads rho, only once contacts exist, refreshed by its policy and updated to first order
//      in between;
//   3. contact forces: geometry -> the law's kernel (dem/laws/registry.hpp) -> sums; walls by
//      the mirror rule;
//   4. boundary: the walls move or the periodic cell shrinks (affine remap) by a fixed strain
//      per step (isostatic servo: shared among the axes so that their stresses stay equal);
//   5. integration: semi-implicit Euler with Cundall's local (non-viscous) damping, optional
//      viscous damping and mass scaling; a non-finite position stops the run. One pass over
//      the particles also adds the force pass's threads' rows, applies the cell's remap and
//      takes what stages 1 and 6 read (the largest move since the build, the stiffness);
//   6. time step from the largest critical stiffness per particle: dt = safety sqrt(m_i / K_i);
//      an overlap beyond 1.5 R or a non-finite force stops the run with the contact and step;
//   7. measurement at density intervals; checkpoints (dem/io/checkpoint.hpp) on wall time.
// A press cycle (CompactionOptions::cycle) runs the same stages through its phases (Phase):
// after the compression the walls hold, then move back (stop_reached -> cycle_phase).
// Friction (CompactionOptions::friction, wall_friction, punch_friction > 0): the tangential
// spring of laws/tangential.hpp on every contact in stage 3, and rotation in stage 5; a
// frictionless scene compiles neither (Compaction<Law, false>) and keeps its numbers.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "dem/common/law_model.hpp"
#include "dem/common/loading_path.hpp"
#include "dem/engine/packer.hpp"
#include "dem/voronoi/voronoi.hpp"

namespace densa::engine {

// The phases of a press cycle (CompactionOptions::cycle), in order; a plain compaction stays
// in `compress`.
enum class Phase { compress, hold, unload, release, done };
inline constexpr std::array<const char*, 5> kPhaseNames{"compress", "hold", "unload", "release", "done"};

struct CompactionOptions {
  PathKind loading = PathKind::isostatic;  // isostatic or die (z compressed, x and y fixed)
  bool single_action = false;       // die between walls: only the top punch (z hi) moves; the
                                    // bottom one stays (default: both close, double action)
  double rho_max = 0.95;            // stop at this relative density, in (initial, 1)
  bool servo = false;               // isostatic by stress: the axes share the strain so that
                                    // their stresses stay equal (the mean strain per step kept)
  double servo_gain = 10.0;         // relative strain-rate change per relative stress excess
  double stress_max = 0.0;          // ... or when the mean stress reaches this [Pa] (0: off)
  double punch_stress_max = 0.0;    // ... or when the top punch stress reaches this [Pa] (die
                                    // between walls; 0: off)
  // The press cycle (die between walls): the compression above, then `hold_steps` at rest,
  // the punch drawn back until the larger punch force is below `release_fraction` of its peak,
  // then the die walls drawn back until theirs are (the compact released, as after ejection,
  // without the drag through the die: docs/physics.md, "Press cycle"). The walls move at
  // strain_per_step in both.
  bool cycle = false;
  long hold_steps = 0;
  double release_fraction = 1e-3;
  long cycle_output_steps = 25;     // a curve point every this many steps after the compression
  double strain_per_step = 2e-6;    // log strain of each loaded axis per step (sets I)
  double dt_safety = 0.3;           // dt = safety * min_i sqrt(m_i / K_i), in (0, 1.4)
  double fixed_dt = 0.0;            // > 0: use this step instead (tests of the stability check)
  double local_damping = 0.7;       // Cundall's non-viscous damping, in [0, 1)
  double viscous_damping = 0.0;     // fraction of critical, pair contacts, in [0, 1)
  double mass_scale = 1.0;          // multiplies every mass (quasi-static runs), >= 1
  double skin = 0.2;                // neighbour skin / smallest radius
  // Coulomb friction coefficients (0: frictionless): between particles, against the walls of x
  // and y (the die wall), against the walls of z (the punches).
  double friction = 0.0, wall_friction = 0.0, punch_friction = 0.0;
  // Refresh policy: with the first-order update, 0.3 / 0.05 keep the rho the law reads closer
  // to the cells than 0.1 / 0.02 did with plain box scaling, at a third of the tessellations
  // (bench_skip).
  double voronoi_displacement = 0.3;   // re-tessellate when a particle moved this x R_min off
                                       // the affine field since the last tessellation
  double voronoi_volume = 0.05;     // ... or the box volume changed by this (log) fraction
  bool voronoi_predict = true;      // in between, cell volumes follow the motion to first
                                    // order (false: they scale with the box)
  int voronoi_every = 0;            // > 0: re-tessellate every k steps instead
  bool voronoi_skip_below_rho0 = true;  // no refresh while every cell is certainly below rho0
  voronoi::Backend voronoi_backend = voronoi::Backend::voro;  // the same cells to rounding
  double output_drho = 0.005;       // a measurement every this much density
  long max_steps = 50000000;
  int threads = 1;                  // threads (the team) of every per-particle and per-contact pass
  bool sort_particles = true;       // store particles in spatial order (layers) for the cache;
                                    // hooks and messages still use the input order
  double progress_seconds = 5.0;    // progress line on stderr at most this often (0: silent)
  std::string checkpoint;           // file to checkpoint to (empty: none)
  double checkpoint_seconds = 60.0; // wall time between checkpoints
  bool resume = false;              // continue from `checkpoint` when it exists (same inputs)

  bool frictional() const { return friction > 0 || wall_friction > 0 || punch_friction > 0; }
  void validate() const;
  // Every option that changes a result, at full precision (provenance, checkpoint key).
  laws::Description describe() const;
};

struct Measurement {
  long step = 0;
  double time = 0.0, dt = 0.0;
  double density = 0.0;
  std::array<double, 3> love_weber{};     // sxx, syy, szz [Pa], compression positive
  std::array<double, 6> wall_stress{};    // xlo, xhi, ylo, yhi, zlo, zhi [Pa] (walls only)
  double coordination = 0.0;              // particle-particle contacts per particle
  double inertial_number = 0.0;           // strain rate * d * sqrt(rho_s / p)
  double kinetic_energy = 0.0, wall_work = 0.0;  // [J], kinetic with rotation
  // Energy bookkeeping: boundary work = kinetic + contact work (stored elastically and
  // dissipated plastically by the law) + local-damping dissipation, to discretisation error.
  double contact_work = 0.0, damping_work = 0.0;  // [J]
  double friction_work = 0.0;  // [J] dissipated by sliding (part of contact_work)
  // Net tangential force on each wall / its area [Pa], as a vector (walls and friction only):
  // the force the particles drag the wall with.
  std::array<std::array<double, 3>, 6> wall_shear{};
  long tessellations = 0, neighbour_builds = 0;
  double max_rho_local = 0.0;
  long contacts_at_rho_cap = 0;  // contacts that read rho at the law's cap in the last step
  int phase = 0;  // Phase, as its number
};

// What a press cycle leaves: the state at the peak, after unloading, after the release.
struct CycleSummary {
  bool done = false;
  double peak_density = 0.0, peak_punch_stress = 0.0;  // top punch [Pa]
  double peak_bottom_ratio = 0.0;  // bottom / top punch stress at the peak
  double peak_die_stress = 0.0;    // mean of the four die walls [Pa]
  double unloaded_density = 0.0;   // in the die, punch off
  double residual_die_stress = 0.0;  // die walls after unloading [Pa]: the stress locked in
  // The compact after the release: its spring-back against the die at the peak, axial
  // (height) and radial (mean of x and y), measured by the walls where they let go
  // (engine.cpp, finish_cycle), and its density (the peak's over that growth).
  double final_density = 0.0, springback_axial = 0.0, springback_radial = 0.0;
  std::array<double, 3> residual_stress{};  // Love-Weber of the free compact [Pa]
};

// Where a run's wall time went: the steady clock read around each stage of every step, as
// LAMMPS's timing breakdown (Pair, Neigh, ...). What is left of wall_seconds (the first
// neighbour build, a resume, the last curve point) is other().
struct StageSeconds {
  double neighbours = 0.0;     // the rebuild test, and the builds
  double radii = 0.0;          // volume-conserving free radii
  double local_density = 0.0;  // tessellations (voronoi_seconds of them), updates and checks
  double forces = 0.0;         // and the particles' update, which runs in its region (not under the servo)
  double boundary = 0.0;       // walls, cell and servo
  double integration = 0.0;    // the next step size (and under the servo the particles' update)
  double output = 0.0;         // curve points, observer, checkpoints, progress, stop tests
  double sum() const { return neighbours + radii + local_density + forces + boundary + integration + output; }
};

struct CompactionResult {
  std::vector<Measurement> curve;
  long resumed_from_step = -1;  // >= 0 when the run continued a checkpoint
  bool reached_target = false;
  std::string stop_reason;
  CycleSummary cycle;  // press cycles only
  double wall_seconds = 0.0;
  StageSeconds stages;
  double other_seconds() const { return wall_seconds - stages.sum(); }
  long steps = 0, tessellations = 0, neighbour_builds = 0;
  // Pairs that left the neighbour list with a law state and came back to it, taking the state
  // again (the state does not depend on the skin); 0 for a law without one.
  long states_returned = 0;
  long voronoi_exact_fallbacks = 0;  // tessellations by CGAL: voro++'s cells did not tile, or one was empty
  long refreshes_skipped = 0;  // steps whose refresh the policy asked for but the rho0 bound
                               // made unnecessary (every cell certainly below rho0)
  // How far the rho the law read had drifted from the truth when a tessellation refreshed it
  // (largest and rms over particles and refreshes): the error of the refresh policy.
  double rho_jump_max = 0.0, rho_jump_rms = 0.0;
  double rho_jump_mean = 0.0;  // signed (new cells - read): > 0 when the law read rho too low
  long predictions = 0;  // first-order updates of the cells between tessellations
  double voronoi_seconds = 0.0;
  // Contacts that read rho at the law's cap (rho_cap, where the Harthong stiffness stops
  // growing): steps with any, the most in one step, the first such step (-1: none).
  long rho_cap_steps = 0, rho_cap_contacts_max = 0, rho_cap_first_step = -1;
};

// Optional hooks for tests and studies: initial velocities, and an observer called after every
// step with the positions and velocities (return false to stop the run).
struct RunHooks {
  std::vector<Eigen::Vector3d> initial_velocity;
  std::vector<Eigen::Vector3d> initial_angular_velocity;  // frictional scenes only
  std::function<bool(long step, double time, const std::vector<Eigen::Vector3d>& x,
                     const std::vector<Eigen::Vector3d>& v, int active_contacts)>
      observer;
  // Called at every measurement with the particles (for VTK snapshots).
  std::function<void(const Measurement& m, const std::vector<Eigen::Vector3d>& x,
                     const std::vector<double>& radius, const std::vector<double>& rho_local)>
      on_measure;
  // Called at every curve point, after on_measure; returning false stops the run there (the
  // curve ends with that point, stop_reason says so). A scripting front end's callback.
  std::function<bool(const Measurement& m)> on_point;
};

// Runs the compaction of `packing` with `law` for `material`. Throws InputError for bad
// options and SimulationError (contact, step, stiffness) when the run goes unstable.
CompactionResult run_compaction(const Packing& packing, const Material& material,
                                const LawOptions& law, const CompactionOptions& opt,
                                const RunHooks& hooks = {});

}  // namespace densa::engine
