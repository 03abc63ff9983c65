// densa fit's argument struct turned into the fit's options: the one part of the shared runs
// that needs the fit module (Ceres, NLopt), so the commands that do not fit link none of it.
#include <fmt/format.h>
#include <sstream>
#include <stdexcept>

#include "apps/runs.hpp"
#include "dem/common/error.hpp"
#include "dem/common/names.hpp"

namespace densa::apps {

fit::FitOptions fit_options(const FitArgs& a) {
  fit::FitOptions opt;
  opt.mode = parse_name(fit::kFitModeNames, a.mode, "--fit");
  opt.solver = parse_name(fit::kSolverNames, a.solver, "--solver");
  opt.residual = parse_name(fit::kResidualNames, a.residual, "--residual");
  opt.loss = parse_name(fit::kLossNames, a.loss, "--loss");
  opt.global = parse_name(fit::kGlobalNames, a.global, "--global");
  opt.loss_scale = a.loss_scale;
  opt.h_convention = parse_name(laws::kHConventionNames, a.h_convention, "--h-convention");
  opt.multistart = a.multistart;
  opt.seed = a.seed;
  opt.stress_floor = a.stress_floor;
  opt.axial_weight = a.axial_weight;
  opt.lateral_weight = a.lateral_weight;
  opt.volume_conserving = a.volume_conserving;
  opt.surface_fraction = a.surface_fraction;
  opt.fit_surface_fraction = a.fit_surface_fraction;
  opt.fit_density_exponent = a.fit_density_exponent;
  {
    const auto comma = a.rho_range.find(',');
    try {
      if (comma == std::string::npos) throw std::invalid_argument("");
      opt.rho_min = std::stod(a.rho_range.substr(0, comma));
      opt.rho_max = std::stod(a.rho_range.substr(comma + 1));
    } catch (const std::exception&) {
      throw InputError(fmt::format("--rho-range '{}' must be MIN,MAX (e.g. 0.6,0.97)", a.rho_range));
    }
  }
  std::stringstream fs(a.fix);
  for (std::string item; std::getline(fs, item, ',');)
    if (!item.empty()) opt.fixed.push_back(item);
  return opt;
}

}  // namespace densa::apps
