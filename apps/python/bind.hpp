#pragma once
// The Python module's glue: keyword arguments into the front ends' argument structs
// (apps/runs.hpp, the CLI's option names in snake_case and its defaults), curves and packings
// between numpy and the io structs. No run logic here: the runs are apps/runs.cpp's.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "apps/runs.hpp"
#include "dem/common/packing.hpp"
#include "dem/io/curve_file.hpp"

namespace densa::python {

namespace py = pybind11;

// A curve: numpy columns by name (the CLI CSV's column names, in order) and the metadata
// lines as (key, value) pairs in file order.
struct Curve {
  py::dict columns;
  py::list meta;
};

Curve to_python(const io::CurveFile& f);
io::CurveFile to_curve_file(const Curve& c);

// A packing from a file path or a dict of numpy arrays (centres (N,3) [m], radii (N,) [m],
// lo, hi (3,) [m], periodic: bool or three, seed, source); `name` says which, for the metadata.
// overlap_tol as Packing::validate's (Packing::kAnyOverlap for a tessellation's input).
Packing to_packing(const py::object& packing, std::string* name, double overlap_tol = 1e-3);
py::dict to_python(const Packing& p);

// Reads keyword arguments into struct fields. One list of fields per struct (the *_fields
// functions below) serves the parsing and the docstrings (Docs).
class Kwargs {
 public:
  Kwargs(std::string function, const py::kwargs& kw);
  void field(const char* name, double& v);
  void field(const char* name, int& v);
  void field(const char* name, long& v);
  void field(const char* name, unsigned& v);
  void field(const char* name, bool& v);
  void field(const char* name, std::string& v);  // str or os.PathLike; None: the default
  void field(const char* name, std::optional<double>& v);
  void field(const char* name, std::optional<std::string>& v);
  void field(const char* name, std::vector<std::string>& v);  // {name: value} or ["name=value"]
  void coeffs(const char* name, apps::LawArgs& law);  // a file path, or a dict (JSON of a coeffs file)
  void numbers(const char* name, std::string& v, std::size_t count);  // "a,b,c" or `count` numbers
  void list(const char* name, std::string& v);  // "a,b" or a list of strings
  py::object take(const char* name);  // an argument handled by the caller (None when absent)
  // Raises TypeError naming the unknown keywords; returns the call as typed, for provenance.
  std::string finish();

 private:
  py::object get(const char* name);  // null when absent or None
  std::string function_;
  py::dict kw_;
  std::string call_;
};

// Writes `name=default` of every field, for the docstrings.
class Docs {
 public:
  template <class T>
  void field(const char* name, const T& v) { add(name, py::repr(py::cast(v))); }
  void field(const char* name, const std::string& v) { add(name, v.empty() ? "None" : "'" + v + "'"); }
  void field(const char* name, const std::vector<std::string>&) { add(name, "None"); }
  void coeffs(const char* name, const apps::LawArgs&) { add(name, "None"); }
  void numbers(const char* name, const std::string& v, std::size_t) { field(name, v); }
  void list(const char* name, const std::string& v) { field(name, v); }
  std::string text;

 private:
  void add(const char* name, const std::string& value);
};

template <class B, class M>
void material_fields(B& b, M& a) {
  b.field("material", a.name);
  b.field("materials", a.file);
  b.field("sigma0_MPa", a.sigma0_mpa);
  b.field("m", a.m);
  b.field("E_GPa", a.e_gpa);
  b.field("nu", a.nu);
  b.field("density", a.density);
}

template <class B, class L>
void law_fields(B& b, L& a) {
  b.field("law", a.law);
  b.coeffs("coeffs", a);
  b.field("h_convention", a.h_convention);
  b.field("rho0", a.rho0);
  b.field("rho_cap", a.rho_cap);
  b.field("law_param", a.law_params);
  b.field("volume_conserving", a.volume_conserving);
  b.field("surface_fraction", a.surface_fraction);
}

// `name=default, ...` of a struct's fields (its default values), for a docstring.
template <class Args>
std::string defaults(void (*fields)(Docs&, const Args&)) {
  Docs d;
  fields(d, Args{});
  return d.text;
}

void bind_curve(py::module_& m);
void bind_unitcell(py::module_& m);
void bind_fit(py::module_& m);
void bind_dem(py::module_& m);

}  // namespace densa::python
