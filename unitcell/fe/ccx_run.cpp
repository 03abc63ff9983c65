#include "unitcell/fe/ccx_run.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <regex>
#include <sstream>

#include "dem/common/error.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/io/text_file.hpp"
#include "unitcell/fe/ccx_dat.hpp"
#include "unitcell/fe/process.hpp"

namespace densa::unitcell::fe {
namespace fs = std::filesystem;
namespace {

constexpr const char* kMarker = "finished";

// The marker: "key: value" lines, the inputs first.
std::string format_marker(const CcxJob& job, const CcxRun& r) {
  return fmt::format("inputs: {}\nnodes: {}\nelements: {}\nwall_seconds: {}\nexit: {}\n", job.inputs,
                     r.nodes, r.elements, r.wall_seconds, r.exit_code);
}

}  // namespace

std::string ccx_version(const std::string& ccx) {
  const auto r = run_process({ccx, "-v"});
  if (r.spawn_error != 0)
    throw InputError(fmt::format("fe-reference: CalculiX '{}' not found (apt-get install "
                                 "calculix-ccx)",
                                 ccx));
  const auto v = scan_ccx_log(r.output).solver_version;
  if (v.empty())
    throw InputError(fmt::format("fe-reference: '{} -v' printed no version: is it CalculiX?", ccx));
  return v;
}

std::optional<CcxRun> find_finished_run(const CcxJob& job) {
  const fs::path dir(job.dir);
  const auto marker = io::read_text_file((dir / kMarker).string());
  if (!marker || !fs::exists(dir / "cell.dat")) return std::nullopt;
  CcxRun r;
  r.dir = job.dir;
  r.from_cache = true;
  bool same_inputs = false;
  std::istringstream in(*marker);
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(": ");
    if (colon == std::string::npos) return std::nullopt;  // not a marker of this version
    const std::string key = line.substr(0, colon), value = line.substr(colon + 2);
    try {
      if (key == "inputs") same_inputs = value == job.inputs;
      else if (key == "nodes") r.nodes = std::stoul(value);
      else if (key == "elements") r.elements = std::stoul(value);
      else if (key == "wall_seconds") r.wall_seconds = std::stod(value);
      else if (key == "exit") r.exit_code = std::stoi(value);
    } catch (const std::exception&) {
      return std::nullopt;  // a damaged marker: solve again rather than trust it
    }
  }
  if (!same_inputs) return std::nullopt;
  r.log = io::read_text_file((dir / "cell.log").string()).value_or("");
  return r;
}

CcxRun run_ccx(const CcxJob& job, const std::string& deck, std::size_t nodes, std::size_t elements,
               std::chrono::steady_clock::time_point started, bool verbose,
               const std::function<void(double step_time, double seconds)>& on_step) {
  const fs::path dir(job.dir);
  fs::create_directories(dir);
  fs::remove(dir / kMarker);  // first: from here on the folder holds no finished run
  fs::remove(dir / "cell.dat");
  io::write_text_atomic((dir / "cell.inp").string(), deck);
  CcxRun r;
  r.dir = job.dir;
  r.nodes = nodes;
  r.elements = elements;
  static const std::regex total(R"(actual total time=\s*(\S+))");
  double last_print = -1.0;
  const auto progress = [&](std::string_view line) {
    if (!verbose && !on_step) return;
    std::match_results<std::string_view::const_iterator> m;
    if (!std::regex_search(line.begin(), line.end(), m, total)) return;
    const double t = std::atof(std::string(m[1].first, m[1].second).c_str());
    const auto el = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (on_step) on_step(t, el);
    if (verbose && t - last_print >= 0.05) {
      std::fprintf(stderr, "densa fe-reference: step time %.3f, %.0f s\n", t, el);
      last_print = t;
    }
  };
  const std::string threads = std::to_string(job.threads);
  const auto p = run_process({job.ccx, "-i", "cell"}, job.dir,
                             {{"OMP_NUM_THREADS", threads}, {"CCX_NPROC_EQUATION_SOLVER", threads}},
                             progress);
  if (p.spawn_error != 0)
    throw SimulationError(fmt::format("fe-reference: cannot start CalculiX '{}': {}", job.ccx,
                                      std::strerror(p.spawn_error)));
  r.log = p.output;
  io::write_text_atomic((dir / "cell.log").string(), r.log);
  if (p.signal != 0)
    throw SimulationError(fmt::format("fe-reference: CalculiX was ended by signal {} ({}); see {}",
                                      p.signal, strsignal(p.signal), (dir / "cell.log").string()));
  r.exit_code = p.exit_code;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  io::write_text_atomic((dir / kMarker).string(), format_marker(job, r));
  return r;
}

}  // namespace densa::unitcell::fe
