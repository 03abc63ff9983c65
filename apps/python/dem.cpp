// densa.pack, densa.compact, densa.voronoi, densa.read_packing, densa.write_packing: `densa
// pack`, `compact` and `voronoi` (apps/runs.hpp), packings as dicts of numpy arrays.
#include <exception>
#include <fmt/format.h>

#include "apps/python/bind.hpp"
#include "dem/common/error.hpp"
#include "dem/io/packing_file.hpp"
#include "dem/io/provenance.hpp"

namespace densa::python {

Packing to_packing(const py::object& packing, std::string* name, double overlap_tol) {
  if (!py::isinstance<py::dict>(packing)) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(packing));
    if (name) *name = path;
    return io::read_packing_file(path, overlap_tol);
  }
  const auto d = py::reinterpret_borrow<py::dict>(packing);
  auto array = [&](const char* key, int ncols) {
    if (!d.contains(key)) throw InputError(fmt::format("packing dict: missing '{}'", key));
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(d[key]);
    const bool ok = a && (ncols == 0 ? a.ndim() == 1 : a.ndim() == 2 && a.shape(1) == ncols);
    if (!ok)
      throw InputError(fmt::format("packing dict: '{}' must be an array of shape {}", key,
                                   ncols == 0 ? "(N,)" : "(N, 3)"));
    return a;
  };
  Packing p;
  const auto centres = array("centres", 3), radii = array("radii", 0);
  const auto lo = array("lo", 0), hi = array("hi", 0);
  if (radii.size() != centres.shape(0))
    throw InputError(fmt::format("packing dict: {} centres but {} radii", centres.shape(0), radii.size()));
  if (lo.size() != 3 || hi.size() != 3) throw InputError("packing dict: 'lo' and 'hi' must have three numbers");
  for (py::ssize_t i = 0; i < centres.shape(0); ++i) {
    p.centres.emplace_back(centres.at(i, 0), centres.at(i, 1), centres.at(i, 2));
    p.radii.push_back(radii.at(i));
  }
  p.lo = {lo.at(0), lo.at(1), lo.at(2)};
  p.hi = {hi.at(0), hi.at(1), hi.at(2)};
  if (d.contains("periodic")) {
    const py::object per = d["periodic"];
    if (py::isinstance<py::bool_>(per)) {
      p.periodic.fill(per.cast<bool>());
    } else {
      const auto v = per.cast<std::vector<bool>>();
      if (v.size() != 3) throw InputError("packing dict: 'periodic' must be a bool or three");
      p.periodic = {v[0], v[1], v[2]};
    }
  }
  if (d.contains("seed")) p.seed = d["seed"].cast<unsigned>();
  p.source = d.contains("source") ? py::str(d["source"]).cast<std::string>() : "a packing dict from Python";
  p.validate(overlap_tol);
  if (name) *name = "(a packing dict from Python)";
  return p;
}

py::dict to_python(const Packing& p) {
  const auto n = static_cast<py::ssize_t>(p.centres.size());
  py::array_t<double> centres({n, py::ssize_t(3)}), radii(n), lo(3), hi(3);
  auto c = centres.mutable_unchecked<2>();
  auto r = radii.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    for (py::ssize_t a = 0; a < 3; ++a) c(i, a) = p.centres[i][a];
    r(i) = p.radii[i];
  }
  for (py::ssize_t a = 0; a < 3; ++a) {
    lo.mutable_at(a) = p.lo[a];
    hi.mutable_at(a) = p.hi[a];
  }
  py::dict d;
  d["centres"] = centres;
  d["radii"] = radii;
  d["lo"] = lo;
  d["hi"] = hi;
  d["periodic"] = py::make_tuple(p.periodic[0], p.periodic[1], p.periodic[2]);
  d["seed"] = p.seed;
  d["source"] = p.source;
  d["density"] = p.density();
  return d;
}

namespace {

template <class B, class A>
void pack_fields(B& b, A& a) {
  b.field("count", a.count);
  b.field("radius_mm", a.radius_mm);
  b.field("polydispersity", a.polydispersity);
  b.field("density", a.density);
  b.numbers("box_mm", a.box_mm, 3);
  b.field("periodic", a.periodic);
  b.field("seed", a.seed);
}

template <class B, class A>
void compact_fields(B& b, A& a) {
  material_fields(b, a.material);
  law_fields(b, a.law);
  b.field("path", a.path);
  b.field("boundary", a.boundary);
  b.field("rho_max", a.rho_max);
  b.field("stress_max_MPa", a.stress_max_mpa);
  b.field("strain_per_step", a.strain_per_step);
  b.field("dt_safety", a.dt_safety);
  b.field("damping", a.damping);
  b.field("viscous_damping", a.viscous_damping);
  b.field("fixed_dt", a.fixed_dt);
  b.field("mass_scale", a.mass_scale);
  b.field("skin", a.skin);
  b.field("voronoi_displacement", a.voronoi_displacement);
  b.field("voronoi_volume", a.voronoi_volume);
  b.field("voronoi_every", a.voronoi_every);
  b.field("servo", a.servo);
  b.field("no_voronoi_skip", a.no_voronoi_skip);
  b.field("no_voronoi_predict", a.no_voronoi_predict);
  b.field("voronoi_backend", a.voronoi_backend);
  b.field("single_action", a.single_action);
  b.field("cycle", a.cycle);
  b.field("punch_stress_MPa", a.punch_stress_max_mpa);
  b.field("hold_steps", a.hold_steps);
  b.field("release_fraction", a.release_fraction);
  b.field("cycle_output_steps", a.cycle_output_steps);
  b.field("friction", a.friction);
  b.field("wall_friction", a.wall_friction);
  b.field("punch_friction", a.punch_friction);
  b.field("output_drho", a.output_drho);
  b.field("threads", a.threads);
  b.field("checkpoint", a.checkpoint);
  b.field("checkpoint_seconds", a.checkpoint_seconds);
  b.field("resume", a.resume);
}

std::string fspath(const py::object& path) { return py::str(py::module_::import("os").attr("fspath")(path)); }

}  // namespace

void bind_dem(py::module_& m) {
  m.def(
      "pack",
      [](const py::kwargs& kw) {
        apps::PackArgs a;
        Kwargs k("densa.pack", kw);
        pack_fields(k, a);
        k.finish();
        const Packing p = [&] {
          py::gil_scoped_release nogil;
          return engine::random_packing(apps::pack_options(a));
        }();
        return to_python(p);
      },
      ("pack(**keywords) -> dict\n\n"
       "Random loose packing (densa pack): a dict with centres (N, 3) and radii (N,) in m, "
       "the box lo and hi (3,) in m, periodic (three bools), seed, source, density. "
       "box_mm: 'x,y,z' or three numbers.\n\nKeywords and defaults: " +
       defaults<apps::PackArgs>(&pack_fields<Docs, const apps::PackArgs>))
          .c_str());

  m.def(
      "compact",
      [](const py::object& packing, const py::kwargs& kw) {
        apps::CompactArgs a;
        Kwargs k("densa.compact", kw);
        compact_fields(k, a);
        const py::object callback = k.take("callback");
        const std::string call = k.finish();
        const Packing p = to_packing(packing, &a.packing);
        const Material mat = apps::resolve_material(a.material);
        const LawOptions law = apps::resolve_law(a.law, &a.material);
        const engine::CompactionOptions o = apps::compaction_options(a, p);
        const apps::CompactionTable table = apps::compaction_table(p, o);
        const std::vector<std::string> columns = table.columns();
        // Every curve point: Ctrl-C, then the callback with the point's row; False stops the
        // run there; an exception stops it and is raised once the engine has returned.
        std::exception_ptr error;
        engine::RunHooks hooks;
        hooks.on_point = [&](const engine::Measurement& pt) {
          py::gil_scoped_acquire gil;
          try {
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
            if (callback.is_none()) return true;
            const std::vector<double> row = table.row(pt);
            py::dict point;
            for (std::size_t j = 0; j < columns.size(); ++j) point[py::str(columns[j])] = row[j];
            const py::object answer = callback(point);
            return answer.is_none() || answer.cast<bool>();
          } catch (...) {
            error = std::current_exception();
            return false;
          }
        };
        const engine::CompactionResult r = [&] {
          py::gil_scoped_release nogil;
          return engine::run_compaction(p, mat, law, o, hooks);
        }();
        if (error) std::rethrow_exception(error);
        return to_python(apps::compaction_curve(a, p, mat, law, o, r,
                                                io::provenance("densa.compact (Python)", call)));
      },
      py::arg("packing"),
      ("compact(packing, callback=None, **keywords) -> Curve\n\n"
       "DEM compaction (densa compact) of a packing: a packing file or a dict like "
       "densa.pack's. Returns the curve of `densa compact --out` (same columns and "
       "metadata; 'result' says whether rho_max was reached or why the run stopped).\n"
       "callback(point) is called at every curve point with a dict of that row (the curve's "
       "column names); returning False stops the run there (None or True continue): the curve "
       "ends with that point. An exception raised in the callback stops the run and is "
       "raised. The GIL is released while the engine runs.\n\nKeywords and defaults: callback=None, " +
       defaults<apps::CompactArgs>(&compact_fields<Docs, const apps::CompactArgs>))
          .c_str());

  m.def(
      "voronoi",
      [](const py::object& packing, const std::string& backend, int threads) {
        std::string name;
        const Packing p = to_packing(packing, &name, Packing::kAnyOverlap);  // compacted ones too
        const auto cells = [&] {
          py::gil_scoped_release nogil;
          return apps::voronoi_cells(p, name, io::provenance("densa.voronoi (Python)", "densa.voronoi(" + name + ")"),
                                     backend, threads);
        }();
        return to_python(cells.table);
      },
      py::arg("packing"), py::kw_only(), py::arg("backend") = "voro++", py::arg("threads") = 1,
      "voronoi(packing, *, backend='voro++', threads=1) -> Curve\n\n"
      "Power-Voronoi cells of a packing (densa voronoi): columns particle, x_m, y_m, z_m, r_m, "
      "cell_volume_m3, rho_local (the local solid fraction). backend: voro++ or cgal. The spheres may "
      "overlap (a compacted packing).");

  m.def("read_packing", [](const py::object& path) { return to_python(io::read_packing_file(fspath(path))); },
        py::arg("path"), "Reads a packing file (densa pack, YADE text) into a packing dict");
  m.def(
      "write_packing",
      [](const py::object& path, const py::object& packing) {
        const Packing p = to_packing(packing, nullptr);
        io::write_packing_file(fspath(path), p, io::provenance("densa.write_packing (Python)", "densa.write_packing"));
      },
      py::arg("path"), py::arg("packing"), "Writes a packing dict as a packing file (atomically)");
}

}  // namespace densa::python
