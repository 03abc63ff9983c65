// densa.Curve, densa.read_curve, densa.write_curve: the curve files of dem/io.
#include <fmt/format.h>

#include "apps/python/bind.hpp"
#include "dem/common/error.hpp"

namespace densa::python {

Curve to_python(const io::CurveFile& f) {
  Curve c;
  for (std::size_t j = 0; j < f.columns.size(); ++j) {
    py::array_t<double> col(static_cast<py::ssize_t>(f.rows.size()));
    auto w = col.mutable_unchecked<1>();
    for (std::size_t i = 0; i < f.rows.size(); ++i) w(static_cast<py::ssize_t>(i)) = f.rows[i][j];
    c.columns[py::str(f.columns[j])] = col;
  }
  for (const auto& [k, v] : f.meta) c.meta.append(py::make_tuple(k, v));
  return c;
}

io::CurveFile to_curve_file(const Curve& c) {
  io::CurveFile f;
  for (const auto item : c.meta) {
    const auto pair = py::reinterpret_borrow<py::sequence>(item);
    if (py::len(pair) != 2) throw InputError("Curve.meta: every item must be a (key, value) pair");
    f.meta.emplace_back(py::str(pair[0]).cast<std::string>(), py::str(pair[1]).cast<std::string>());
  }
  std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>> cols;
  for (const auto [k, v] : c.columns) {
    f.columns.push_back(py::str(k).cast<std::string>());
    cols.emplace_back(py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v));
    if (!cols.back() || cols.back().ndim() != 1)
      throw InputError(fmt::format("Curve column {} must be one-dimensional numbers", f.columns.back()));
    if (cols.back().size() != cols.front().size())
      throw InputError(fmt::format("Curve column {} has {} values, column {} has {}", f.columns.back(),
                                   cols.back().size(), f.columns.front(), cols.front().size()));
  }
  const py::ssize_t n = cols.empty() ? 0 : cols.front().size();
  for (py::ssize_t i = 0; i < n; ++i) {
    std::vector<double> row;
    for (const auto& col : cols) row.push_back(col.at(i));
    f.rows.push_back(std::move(row));
  }
  return f;
}

namespace {

py::ssize_t rows(const Curve& c) {
  for (const auto [k, v] : c.columns) return py::len(v);
  return 0;
}

}  // namespace

void bind_curve(py::module_& m) {
  py::class_<Curve>(m, "Curve",
                    "A curve: numpy columns by name (`columns`, a dict in the CSV's column order), "
                    "and the metadata lines (`meta`, a list of (key, value) pairs in file order).\n"
                    "curve['rho'] is a column; curve.find_meta('result') one metadata value.")
      .def(py::init([](py::dict columns, py::object meta) {
             Curve c;
             for (const auto [k, v] : columns) c.columns[k] = py::array_t<double, py::array::forcecast>::ensure(v);
             if (py::isinstance<py::dict>(meta)) {
               for (const auto [k, v] : py::reinterpret_borrow<py::dict>(meta)) c.meta.append(py::make_tuple(k, v));
             } else if (!meta.is_none()) {
               for (const auto item : meta) c.meta.append(py::tuple(py::reinterpret_borrow<py::object>(item)));
             }
             to_curve_file(c);  // checked now: equal lengths, pairs
             return c;
           }),
           py::arg("columns"), py::arg("meta") = py::none(),
           "Curve(columns: dict of name -> 1-D array, meta: list of (key, value) pairs or a dict)")
      .def_readwrite("columns", &Curve::columns)
      .def_readwrite("meta", &Curve::meta)
      .def_property_readonly("names", [](const Curve& c) { return py::list(c.columns.attr("keys")()); },
                             "The column names, in order")
      .def("__getitem__",
           [](const Curve& c, const std::string& name) -> py::object {
             if (!c.columns.contains(name)) {
               std::string have;
               for (const auto [k, v] : c.columns) have += (have.empty() ? "" : ", ") + py::str(k).cast<std::string>();
               throw py::key_error(fmt::format("no column '{}' (columns: {})", name, have));
             }
             return c.columns[py::str(name)];
           })
      .def("__contains__", [](const Curve& c, const std::string& name) { return c.columns.contains(name); })
      .def("__len__", &rows, "The number of rows")
      .def("find_meta",
           [](const Curve& c, const std::string& key) -> py::object {
             for (const auto item : c.meta) {
               const auto pair = py::reinterpret_borrow<py::sequence>(item);
               if (py::str(pair[0]).cast<std::string>() == key) return pair[1];
             }
             return py::none();
           },
           py::arg("key"), "The first metadata value of `key`, or None")
      .def("__repr__", [](const Curve& c) {
        std::string names;
        for (const auto [k, v] : c.columns) names += (names.empty() ? "" : ", ") + py::str(k).cast<std::string>();
        return fmt::format("<densa.Curve: {} rows, {} metadata lines; {}>", rows(c), py::len(c.meta), names);
      });

  m.def("read_curve",
        [](const py::object& path) {
          const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
          return to_python(io::read_curve_file(p));
        },
        py::arg("path"), "Reads and validates a curve file (dem/io): a densa.Curve");
  m.def("write_curve",
        [](const py::object& path, const Curve& c) {
          const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
          io::write_curve_file(p, to_curve_file(c));
        },
        py::arg("path"), py::arg("curve"),
        "Writes a curve file atomically (dem/io: a temporary file renamed into place); refuses "
        "non-finite values, naming the column and row");
}

}  // namespace densa::python
