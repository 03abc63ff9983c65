#pragma once
// Each subcommand registers itself on the top-level app; its callback runs the module.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

namespace densa::apps {

struct Context {
  std::string command_line;  // as typed, recorded in every output file
};

// The commands that fit run in their own program, densa-fit, next to densa: only it links
// Ceres and NLopt (and their 20-odd libraries), so the other commands start in a third of the
// time. densa lists them with these lines and hands them over, arguments unchanged.
struct FitCommand {
  const char* name;
  const char* summary;
};
inline constexpr FitCommand kFitCommands[] = {
    {"fit", "Refit the Harthong coefficients against reference curves (Ceres autodiff through "
            "the unit cell, NLopt global)"},
    {"validate", "Fit on FE references, then DEM with three laws: one report"},
    {"calibrate", "A material to validated Harthong coefficients: FE references, fit, unit-cell "
                  "and DEM checks, one report"},
};
inline const char* fit_command_summary(const char* name) {
  for (const auto& c : kFitCommands)
    if (std::string(c.name) == name) return c.summary;
  return "";
}

// The top-level app of densa and densa-fit (title, --version, one subcommand required).
std::unique_ptr<CLI::App> make_app();

// Parses argv with `app` and runs the chosen command; errors become one line and an exit code
// (2 bad input, 3 a simulation stopped, 4 internal).
int run_app(CLI::App& app, int argc, char** argv);

void register_unitcell(CLI::App& app, const Context& ctx);
void register_fit(CLI::App& app, const Context& ctx);
void register_fe_reference(CLI::App& app, const Context& ctx);
void register_dem(CLI::App& app, const Context& ctx);
void register_validate(CLI::App& app, const Context& ctx);
void register_calibrate(CLI::App& app, const Context& ctx);

}  // namespace densa::apps
