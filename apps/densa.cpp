// densa: the command-line front end. Parses arguments into option structs and calls the modules;
// errors the user can act on are printed as one line and give exit code 2.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "apps/commands.hpp"
#include "dem/common/error.hpp"
#include "dem/io/provenance.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Densa: DEM compaction of metal powders to full density, and calibration of the "
               "high-density contact law.\nVersion " + densa::io::version_string()};
  app.set_version_flag("--version", densa::io::version_string());
  app.require_subcommand(1);
  const densa::apps::Context ctx{densa::io::command_line(argc, argv)};
  densa::apps::register_unitcell(app, ctx);
  densa::apps::register_fit(app, ctx);
  densa::apps::register_fe_reference(app, ctx);
  densa::apps::register_dem(app, ctx);
  densa::apps::register_validate(app, ctx);
  densa::apps::register_calibrate(app, ctx);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const densa::InputError& e) {
    std::fprintf(stderr, "densa: error: %s\n", e.what());
    return 2;
  } catch (const densa::SimulationError& e) {
    std::fprintf(stderr, "densa: simulation stopped: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "densa: internal error: %s\n", e.what());
    return 4;
  }
  return 0;
}
