#include <cstdio>
#include <exception>

#include "apps/commands.hpp"
#include "dem/common/error.hpp"

namespace densa::apps {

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
