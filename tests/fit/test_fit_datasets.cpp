// Regression on the shipped FE reference curves (datasets/fe/, made by densa fe-reference): the
// fitted law reproduces each curve within a stated RMS relative error and beats the published
// coefficients on it. Bounds set from what the fit achieved when the datasets were made
// (lead: 0.020 / 0.022 rms; copper in datasets/README.md), with margin.
#include <catch2/catch.hpp>
#include <filesystem>

#include "fit/fit.hpp"
#include "support/dependency.hpp"

using namespace densa;

namespace {
std::vector<fit::ReferenceCurve> load(const std::string& material) {
  std::vector<fit::ReferenceCurve> c;
  for (const char* path : {"isostatic", "die"})
    c.push_back(fit::read_reference_curve(std::string(DENSA_DATA_DIR) + "/fe/" + material +
                                          "_sc_" + path + ".csv"));
  return c;
}
}  // namespace

TEST_CASE("Per-material fits reproduce the shipped FE curves and beat the published law",
          "[fit][datasets]") {
  for (const char* material : {"lead", "copper"}) {
    // Both curves are read: a missing one fails in CI and is reported NOT RUN elsewhere.
    bool present = true;
    std::string missing;
    for (const char* path : {"isostatic", "die"}) {
      const std::string file =
          std::string(DENSA_DATA_DIR) + "/fe/" + material + "_sc_" + path + ".csv";
      if (!std::filesystem::exists(file)) {
        present = false;
        missing += (missing.empty() ? "" : ", ") + file;
      }
    }
    if (!test::require_dependency(present, "the shipped FE dataset " + missing,
                                  "git checkout -- datasets/fe/ (the files are tracked), or "
                                  "regenerate them with scripts/make-fe-datasets (needs ccx, "
                                  "about 40 minutes)"))
      continue;
    const auto curves = load(material);
    fit::FitOptions opt;
    opt.multistart = 4;
    const auto r = fit::fit(curves, opt);
    for (std::size_t c = 0; c < curves.size(); ++c) {
      INFO(r.fitted_error[c].label << ": fitted rms " << r.fitted_error[c].rms << ", published "
                                   << r.published_error[c].rms);
      CHECK(r.fitted_error[c].rms < 0.035);
      CHECK(r.fitted_error[c].rms < 0.5 * r.published_error[c].rms);
    }
  }
}
