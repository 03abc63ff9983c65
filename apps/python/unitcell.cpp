// densa.unitcell: `densa unitcell` (apps/runs.hpp run_unitcell).
#include "apps/python/bind.hpp"
#include "dem/io/provenance.hpp"

namespace densa::python {
namespace {

template <class B, class A>
void unitcell_fields(B& b, A& a) {
  material_fields(b, a.material);
  law_fields(b, a.law);
  b.field("lattice", a.lattice);
  b.field("path", a.path);
  b.numbers("strain", a.strain, 3);
  b.field("rho_max", a.rho_max);
  b.field("points", a.points);
  b.field("radius_mm", a.radius_mm);
  b.field("rel_tol", a.rel_tol);
}

}  // namespace

void bind_unitcell(py::module_& m) {
  m.def(
      "unitcell",
      [](const py::kwargs& kw) {
        apps::UnitcellArgs a;
        Kwargs k("densa.unitcell", kw);
        unitcell_fields(k, a);
        const std::string call = k.finish();
        const apps::UnitcellRun run = [&] {
          py::gil_scoped_release nogil;
          return apps::run_unitcell(a, io::provenance("densa.unitcell (Python)", call));
        }();
        if (run.rho_capped)
          PyErr_WarnEx(PyExc_RuntimeWarning, "densa.unitcell: rho reached the Harthong guard rho_cap", 1);
        return to_python(run.curve);
      },
      ("unitcell(**keywords) -> Curve\n\n"
       "One sphere in a periodic SC/BCC/FCC cell compacted along a strain path, exactly (densa "
       "unitcell). The curve has the CLI CSV's columns (rho, sxx_MPa, ..., F_100_N, "
       "h_100_over_R, ...) and metadata.\n"
       "Materials: a name in the materials file (materials=None: datasets/materials.toml), or "
       "material='custom' with sigma0_MPa, m, E_GPa, nu; each overrides a named material.\n"
       "coeffs: a coefficients file (densa fit), densa.fit's result, or a dict a1..b2, rho0.\n"
       "law_param: {'kn': 1e5} or ['kn=1e5']. strain: 'dx,dy,dz' or three numbers.\n\n"
       "Keywords and defaults: " +
       defaults<apps::UnitcellArgs>(&unitcell_fields<Docs, const apps::UnitcellArgs>))
          .c_str());
}

}  // namespace densa::python
