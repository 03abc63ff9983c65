// densa.fit: `densa fit` (apps/runs.hpp fit_options, fit::fit, fit::coeffs_json).
#include <fmt/format.h>

#include "apps/python/bind.hpp"
#include "dem/io/provenance.hpp"
#include "fit/report.hpp"

namespace densa::python {
namespace {

template <class B, class A>
void fit_fields(B& b, A& a) {
  b.field("mode", a.mode);  // --fit
  b.field("solver", a.solver);
  b.field("residual", a.residual);
  b.field("loss", a.loss);
  b.field("loss_scale", a.loss_scale);
  b.field("h_convention", a.h_convention);
  b.list("fix", a.fix);
  b.field("global_", a.global);  // --global (a Python keyword)
  b.field("multistart", a.multistart);
  b.field("seed", a.seed);
  b.field("stress_floor", a.stress_floor);
  b.field("axial_weight", a.axial_weight);
  b.field("lateral_weight", a.lateral_weight);
  b.field("volume_conserving", a.volume_conserving);
  b.field("surface_fraction", a.surface_fraction);
  b.field("fit_surface_fraction", a.fit_surface_fraction);
  b.field("fit_density_exponent", a.fit_density_exponent);
  b.numbers("rho_range", a.rho_range, 2);
}

}  // namespace

void bind_fit(py::module_& m) {
  m.def(
      "fit",
      [](const py::sequence& curves, const py::kwargs& kw) {
        apps::FitArgs a;
        Kwargs k("densa.fit", kw);
        fit_fields(k, a);
        const std::string call = k.finish();
        std::vector<fit::ReferenceCurve> refs;
        for (std::size_t i = 0; i < py::len(curves); ++i) {
          const py::object c = curves[i];
          if (py::isinstance<Curve>(c))
            refs.push_back(fit::reference_from_curve_file(to_curve_file(c.cast<const Curve&>()),
                                                          fmt::format("curves[{}]", i)));
          else
            refs.push_back(fit::read_reference_curve(py::str(py::module_::import("os").attr("fspath")(c))));
        }
        const fit::FitOptions opt = apps::fit_options(a);
        const fit::FitResult r = [&] {
          py::gil_scoped_release nogil;
          return fit::fit(refs, opt);
        }();
        const auto prov = io::provenance("densa.fit (Python)", call);
        py::dict out = py::module_::import("json").attr("loads")(fit::coeffs_json(r, opt, refs, prov));
        out["summary"] = fit::summary_text(r, opt, refs);
        return out;
      },
      py::arg("curves"),
      ("fit(curves, **keywords) -> dict\n\n"
       "Refits the Harthong coefficients against reference curves (densa fit): curves are "
       "curve files or densa.Curve objects with the metadata material, sigma0_MPa, m, E_GPa, "
       "nu, lattice, path, source. Returns what the coefficients file holds (json.loads of it): "
       "'coefficients', 'parameters' (value, std_error, ci_low, ci_high, fixed, identifiable "
       "per parameter), 'error_fitted' (rms and max per curve), 'notes', ..., and 'summary' "
       "(the report text). The result passes to densa.unitcell(coeffs=...).\n"
       "fix: 'a1,b1' or a list; rho_range: 'MIN,MAX' or two numbers; mode is --fit, global_ "
       "is --global.\n\n"
       "Keywords and defaults: " +
       defaults<apps::FitArgs>(&fit_fields<Docs, const apps::FitArgs>))
          .c_str());
}

}  // namespace densa::python
