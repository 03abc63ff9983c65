#pragma once
// A ValidationReport as report.md (render_markdown) and as the files it links to
// (write_outputs: the fit plot, one CSV per DEM run, one plot per path and the large run).
#include <string>

#include "apps/validate/report.hpp"

namespace densa::apps::validate {

std::string render_markdown(const ValidationReport& r);

// Into r.options.out; plots are skipped with a message on stderr when gnuplot is missing.
void write_outputs(const ValidationReport& r);

}  // namespace densa::apps::validate
