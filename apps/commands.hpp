#pragma once
// Each subcommand registers itself on the top-level app; its callback runs the module.
#include <CLI/CLI.hpp>
#include <string>

namespace densa::apps {

struct Context {
  std::string command_line;  // as typed, recorded in every output file
};

void register_unitcell(CLI::App& app, const Context& ctx);
void register_fit(CLI::App& app, const Context& ctx);
void register_fe_reference(CLI::App& app, const Context& ctx);
void register_dem(CLI::App& app, const Context& ctx);
void register_validate(CLI::App& app, const Context& ctx);
void register_calibrate(CLI::App& app, const Context& ctx);

}  // namespace densa::apps
