#pragma once
// What a fit writes: the coefficients file (JSON, read back by --coeffs), a human summary, and
// a plot overlaying the references, the published law and the fitted law.
#include <string>
#include <vector>

#include "dem/io/provenance.hpp"
#include "fit/fit.hpp"

namespace densa::fit {

std::string coeffs_json(const FitResult& r, const FitOptions& opt,
                        const std::vector<ReferenceCurve>& curves, const io::Meta& provenance);
std::string summary_text(const FitResult& r, const FitOptions& opt,
                         const std::vector<ReferenceCurve>& curves);
// Returns false when no plot could be made (gnuplot missing).
bool plot_fit(const std::string& png, const FitResult& r, const FitOptions& opt,
              const std::vector<ReferenceCurve>& curves);

const char* mode_name(FitMode m);

}  // namespace densa::fit
