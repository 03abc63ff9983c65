// densa-fit: the commands that fit (fit, validate, calibrate), started by densa with the user's
// arguments unchanged (argv[1] names the command); the only program that links Ceres and NLopt.
#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "dem/io/provenance.hpp"

int main(int argc, char** argv) {
  const auto app = densa::apps::make_app();
  const densa::apps::Context ctx{densa::io::command_line(argc, argv)};
  densa::apps::register_fit(*app, ctx);
  densa::apps::register_validate(*app, ctx);
  densa::apps::register_calibrate(*app, ctx);
  return densa::apps::run_app(*app, argc, argv);
}
