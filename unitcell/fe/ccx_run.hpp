#pragma once
// One CalculiX run in its own folder, and its cache: a folder whose "finished" marker records
// the same inputs is reused instead of solving again. Every file written here (deck, log,
// marker) goes through io::write_text_atomic; the marker is written last, so a run that was
// killed or failed to start is never taken for a finished one.
#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>

namespace densa::unitcell::fe {

struct CcxJob {
  std::string ccx = "ccx";  // the program, searched in PATH when it has no '/'
  int threads = 2;          // OMP_NUM_THREADS and CCX_NPROC_EQUATION_SOLVER
  std::string dir;          // the run's folder, created when missing
  std::string inputs;       // every input that changes the result (FeOptions::cache_inputs)
};

struct CcxRun {
  std::string dir, job = "cell";  // files: dir/cell.inp, .dat, .log, dir/finished
  std::string log;                // what ccx printed (stdout and stderr)
  bool from_cache = false;
  double wall_seconds = 0.0;      // of the run that made it (meshing included)
  std::size_t nodes = 0, elements = 0;  // of the sphere mesh
  int exit_code = 0;              // ccx's own
};

// "CalculiX Version 2.20" from `ccx -v`; throws InputError when the program cannot be run.
std::string ccx_version(const std::string& ccx);

// The finished run in job.dir when its marker records exactly job.inputs and its .dat is
// there; nullopt otherwise (no run, a killed one, or one made from other inputs).
std::optional<CcxRun> find_finished_run(const CcxJob& job);

// Writes the deck, runs ccx -i cell in job.dir (no shell), writes the log and then the marker.
// Progress (step time) goes to stderr when verbose, and to `on_step` (step time in (0, 1], seconds
// since `started`) at every converged increment. Throws SimulationError, with no marker
// written, when ccx cannot be started or is ended by a signal; an exit code of its own (it
// stops with one when it gives up on an increment) is recorded and the run counts as finished.
CcxRun run_ccx(const CcxJob& job, const std::string& deck, std::size_t nodes, std::size_t elements,
               std::chrono::steady_clock::time_point started, bool verbose,
               const std::function<void(double step_time, double seconds)>& on_step = {});

}  // namespace densa::unitcell::fe
