#pragma once
// The curve file format used by every Densa tool (reference data, unit-cell and DEM results):
//
//   # key: value            metadata lines first (tool, version, law, coefficients, ...)
//   rho,sxx_MPa,szz_MPa     one header line, units in the column names
//   0.5236,0,0              numeric rows, comma-separated, no NaN or infinity
//
// Compression is positive. Blank lines are ignored; a '#' line after the header is a comment.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dem/io/text_file.hpp"  // write_text_atomic, read_text_file for every writer and reader

namespace densa::io {

struct CurveFile {
  std::vector<std::pair<std::string, std::string>> meta;  // in file order
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  // rows[i][j] = value of column j at row i

  std::optional<std::string> find_meta(const std::string& key) const;
  std::optional<int> find_column(const std::string& name) const;
  // Column by name; throws InputError naming `where` and the columns present when missing.
  std::vector<double> column(const std::string& name, const std::string& where = "") const;
};

// Reads and validates a curve file; throws InputError naming the file, line and column.
CurveFile read_curve_file(const std::string& path);
// Parses text as a curve file; `name` is used in error messages.
CurveFile parse_curve_text(const std::string& text, const std::string& name);

// Writes atomically (a temporary file renamed into place), so no half-written file is left
// behind as if complete. Throws InputError when the folder is not writable, and, before
// writing anything, when a value is NaN or infinite (naming the column and the 1-based data
// row): the reader would refuse the file.
void write_curve_file(const std::string& path, const CurveFile& curve);
std::string format_curve_text(const CurveFile& curve);

}  // namespace densa::io
