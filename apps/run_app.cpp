#include <cstdio>
#include <exception>

#include "apps/commands.hpp"
#include "dem/common/error.hpp"
#include "dem/io/provenance.hpp"

namespace densa::apps {

std::unique_ptr<CLI::App> make_app() {
  auto app = std::make_unique<CLI::App>(
      "Densa: DEM compaction of metal powders to full density, and calibration of the "
      "high-density contact law.\nVersion " + io::version_string());
  app->set_version_flag("--version", io::version_string());
  app->require_subcommand(1);
  return app;
}

int run_app(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const InputError& e) {
    std::fprintf(stderr, "densa: error: %s\n", e.what());
    return 2;
  } catch (const SimulationError& e) {
    std::fprintf(stderr, "densa: simulation stopped: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "densa: internal error: %s\n", e.what());
    return 4;
  }
  return 0;
}

}  // namespace densa::apps
