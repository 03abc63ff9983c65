// The Python module `densa`: the unit cell, the fit, the DEM (pack, compact, voronoi) and the
// curve files, through the same argument structs and runs as the command line (apps/runs.hpp).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "apps/python/bind.hpp"
#include "dem/common/error.hpp"
#include "dem/io/provenance.hpp"

namespace densa::python {

Kwargs::Kwargs(std::string function, const py::kwargs& kw) : function_(std::move(function)) {
  for (const auto [k, v] : kw) {
    kw_[k] = v;
    call_ += fmt::format("{}{}={}", call_.empty() ? "" : ", ", py::str(k).cast<std::string>(),
                         py::repr(v).cast<std::string>());
  }
}

py::object Kwargs::get(const char* name) {
  if (!kw_.contains(name)) return {};
  py::object v = kw_[name];
  PyDict_DelItemString(kw_.ptr(), name);  // what is left at the end is unknown
  if (v.is_none()) return {};             // None: the default
  return v;
}

namespace {

template <class T>
T cast_or_raise(const std::string& function, const char* name, py::handle v, const char* expected) {
  try {
    return v.cast<T>();
  } catch (const py::cast_error&) {
    throw py::type_error(fmt::format("{}: {}= expects {}, got {}", function, name, expected,
                                     py::repr(v).cast<std::string>()));
  }
}

std::string path_or_str(const std::string& function, const char* name, py::handle v) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::hasattr(v, "__fspath__")) return py::str(py::module_::import("os").attr("fspath")(v));
  throw py::type_error(fmt::format("{}: {}= expects a string, got {}", function, name,
                                   py::repr(v).cast<std::string>()));
}

}  // namespace

void Kwargs::field(const char* name, double& v) {
  if (auto h = get(name)) v = cast_or_raise<double>(function_, name, h, "a number");
}
void Kwargs::field(const char* name, int& v) {
  if (auto h = get(name)) v = cast_or_raise<int>(function_, name, h, "an integer");
}
void Kwargs::field(const char* name, long& v) {
  if (auto h = get(name)) v = cast_or_raise<long>(function_, name, h, "an integer");
}
void Kwargs::field(const char* name, unsigned& v) {
  if (auto h = get(name)) v = cast_or_raise<unsigned>(function_, name, h, "a non-negative integer");
}
void Kwargs::field(const char* name, bool& v) {
  if (auto h = get(name)) v = cast_or_raise<bool>(function_, name, h, "True or False");
}
void Kwargs::field(const char* name, std::string& v) {
  if (auto h = get(name)) v = path_or_str(function_, name, h);
}
void Kwargs::field(const char* name, std::optional<double>& v) {
  if (auto h = get(name)) v = cast_or_raise<double>(function_, name, h, "a number");
}
void Kwargs::field(const char* name, std::optional<std::string>& v) {
  if (auto h = get(name)) v = path_or_str(function_, name, h);
}
void Kwargs::field(const char* name, std::vector<std::string>& v) {
  auto h = get(name);
  if (!h) return;
  if (py::isinstance<py::dict>(h)) {
    for (const auto [k, x] : py::reinterpret_borrow<py::dict>(h))
      v.push_back(py::str(k).cast<std::string>() + "=" + py::str(x).cast<std::string>());
  } else if (py::isinstance<py::str>(h)) {
    v.push_back(h.cast<std::string>());
  } else {
    v = cast_or_raise<std::vector<std::string>>(function_, name, h, "a dict or a list of 'name=value'");
  }
}
void Kwargs::coeffs(const char* name, apps::LawArgs& law) {
  auto h = get(name);
  if (!h) return;
  if (py::isinstance<py::dict>(h)) {
    // A coefficients file's content (densa.fit's result) or the coefficients alone.
    auto d = py::reinterpret_borrow<py::dict>(h);
    py::object file = d;
    if (!d.contains("coefficients") && !d.contains("m_formula")) file = py::dict(py::arg("coefficients") = d);
    law.coeffs_text = py::module_::import("json").attr("dumps")(file).cast<std::string>();
  } else {
    law.coeffs_file = path_or_str(function_, name, h);
  }
}
void Kwargs::numbers(const char* name, std::string& v, std::size_t count) {
  auto h = get(name);
  if (!h) return;
  if (py::isinstance<py::str>(h)) {
    v = h.cast<std::string>();
    return;
  }
  const auto x = cast_or_raise<std::vector<double>>(function_, name, h, "a string 'a,b,..' or numbers");
  if (x.size() != count)
    throw py::type_error(fmt::format("{}: {}= expects {} numbers, got {}", function_, name, count, x.size()));
  // The CLI's text; fmt's shortest round trip keeps the numbers themselves.
  v = fmt::format("{}", fmt::join(x, ","));
}
void Kwargs::list(const char* name, std::string& v) {
  auto h = get(name);
  if (!h) return;
  if (py::isinstance<py::str>(h)) {
    v = h.cast<std::string>();
    return;
  }
  v = fmt::format("{}", fmt::join(cast_or_raise<std::vector<std::string>>(function_, name, h, "a string or a list of strings"), ","));
}
py::object Kwargs::take(const char* name) {
  auto h = get(name);
  return h ? h : py::none();
}

std::string Kwargs::finish() {
  if (py::len(kw_) > 0) {
    std::string names;
    for (const auto [k, v] : kw_) names += (names.empty() ? "" : ", ") + py::str(k).cast<std::string>();
    throw py::type_error(fmt::format("{}() got unexpected keyword arguments: {} (see help({}))", function_,
                                     names, function_));
  }
  return function_ + "(" + call_ + ")";
}

void Docs::add(const char* name, const std::string& value) {
  text += fmt::format("{}{}={}", text.empty() ? "" : ", ", name, value);
}

}  // namespace densa::python

PYBIND11_MODULE(densa, m) {
  namespace py = pybind11;
  m.doc() = "Densa from Python: the unit cell, the fit of the Harthong law, the DEM compaction "
            "(pack, compact, voronoi) and the curve files, the same C++ code as the densa "
            "command line (keywords: its options in snake_case, its defaults).";
  m.attr("__version__") = densa::io::version_string();
  // Densa's errors with their messages: bad input (ValueError), a simulation stopped with a
  // diagnostic (RuntimeError).
  py::register_exception<densa::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<densa::SimulationError>(m, "SimulationError", PyExc_RuntimeError);
  densa::python::bind_curve(m);
  densa::python::bind_unitcell(m);
  densa::python::bind_fit(m);
  densa::python::bind_dem(m);
}
