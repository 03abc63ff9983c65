#pragma once
// `densa validate` as a pipeline: FE references -> per-material fit -> DEM compactions of random
// packings (seeds x {isostatic, die} x {Storåkers, published, fitted Harthong}) and of SC, BCC,
// FCC lattice blocks -> a ValidationReport. No markdown here (render.hpp does that).
#include "apps/validate/options.hpp"
#include "apps/validate/report.hpp"

namespace densa::apps::validate {

// Validates the options, creates options.out and writes there what later runs read back: the
// fitted coefficients (coeffs.json) and the packings (packing_<count>_seed<n>.txt, kept when
// present). Progress on stderr. Throws InputError for bad options or references,
// SimulationError when a compaction goes unstable.
ValidationReport run_validation(const ValidationOptions& opt);

// Mean, min and max of the finite values: the seeds whose curve reached the density (NaN).
Spread spread(const std::vector<double>& values);

}  // namespace densa::apps::validate
