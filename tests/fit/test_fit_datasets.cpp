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

TEST_CASE("Volume-conserving fits carry the die's lateral stress on the shipped FE curves",
          "[fit][datasets][volume]") {
  // Issue #12's target: the unit cell with one fitted coefficient set per material within 3 %
  // rms and 5 % max of each FE column (isostatic szz, die szz, die lateral (sxx + syy)/2) over
  // rho 0.6-0.97. Reached with volume-conserving particles and the density exponent p freed
  // (`densa fit --volume-conserving --fit-surface-fraction --fit-density-exponent
  // --lateral-weight 2 --rho-range 0.6,0.97`, 2026-12-16): rms/max lead 0.027/0.049,
  // 0.008/0.028, 0.017/0.049 (surface fraction 0.836); copper 0.014/0.028, 0.008/0.023,
  // 0.010/0.027 (0.833). Rigid spheres fitted the same way give no lateral stress at all.
  // The bounds are the targets themselves; the surface fractions are the search's
  // results, held here (the search takes 20 s).
  for (const auto& [material, fraction] : {std::pair{"lead", 0.836}, {"copper", 0.833}}) {
    bool present = true;
    for (const char* path : {"isostatic", "die"})
      present = present && std::filesystem::exists(std::string(DENSA_DATA_DIR) + "/fe/" + material +
                                                   "_sc_" + path + ".csv");
    if (!test::require_dependency(present, std::string("the shipped FE dataset of ") + material,
                                  "git checkout -- datasets/fe/"))
      continue;
    const auto curves = load(material);
    fit::FitOptions opt;
    opt.multistart = 4;
    opt.volume_conserving = true;
    opt.surface_fraction = fraction;
    opt.fit_density_exponent = true;
    opt.lateral_weight = 2.0;
    opt.rho_min = 0.6;
    opt.rho_max = 0.97;
    const auto r = fit::fit(curves, opt);
    for (std::size_t c = 0; c < curves.size(); ++c) {
      const auto& e = r.fitted_error[c];
      INFO(e.label << ": axial " << e.rms << "/" << e.max << ", lateral " << e.lateral.rms << "/"
                   << e.lateral.max);
      CHECK(e.rms < 0.03);
      CHECK(e.max < 0.05);
      if (curves[c].path == PathKind::die) {
        REQUIRE(e.lateral.count > 10);
        CHECK(e.lateral.rms < 0.03);
        CHECK(e.lateral.max < 0.05);
        CHECK(r.pairwise_error[c].lateral.rms == Approx(1.0));  // rigid spheres: none at all
      }
    }
  }
}
