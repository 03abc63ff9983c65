#include "dem/io/curve_file.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <iterator>
#include <set>
#include <sstream>

#include "dem/common/error.hpp"

namespace densa::io {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(line);
  while (std::getline(in, cur, ',')) out.push_back(trim(cur));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

std::optional<std::string> CurveFile::find_meta(const std::string& key) const {
  for (const auto& kv : meta)
    if (kv.first == key) return kv.second;
  return std::nullopt;
}

std::optional<int> CurveFile::find_column(const std::string& name) const {
  for (std::size_t j = 0; j < columns.size(); ++j)
    if (columns[j] == name) return static_cast<int>(j);
  return std::nullopt;
}

std::vector<double> CurveFile::column(const std::string& name, const std::string& where) const {
  const auto j = find_column(name);
  if (!j) {
    std::string have;
    for (const auto& c : columns) have += (have.empty() ? "" : ", ") + c;
    throw InputError(fmt::format("{}: no column '{}' (columns: {})", where.empty() ? "curve" : where,
                                 name, have));
  }
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r[*j]);
  return v;
}

CurveFile parse_curve_text(const std::string& text, const std::string& name) {
  CurveFile c;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string line = trim(raw);
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (!c.columns.empty()) continue;  // a comment among the rows
      const std::string body = trim(line.substr(1));
      const auto colon = body.find(':');
      if (colon == std::string::npos) continue;  // a free comment line
      if (colon == 0)
        throw InputError(fmt::format("{}:{}: metadata line must read '# key: value', got '{}'",
                                     name, line_no, line));
      c.meta.emplace_back(trim(body.substr(0, colon)), trim(body.substr(colon + 1)));
      continue;
    }
    if (c.columns.empty()) {
      c.columns = split_commas(line);
      std::set<std::string> seen;
      for (std::size_t j = 0; j < c.columns.size(); ++j) {
        const auto& col = c.columns[j];
        if (col.empty())
          throw InputError(fmt::format("{}:{}: header column {} has no name", name, line_no, j + 1));
        double dummy;
        const auto res = std::from_chars(col.data(), col.data() + col.size(), dummy);
        if (res.ec == std::errc() && res.ptr == col.data() + col.size())
          throw InputError(fmt::format("{}:{}: expected a header line of column names before the "
                                       "data, got the number '{}'",
                                       name, line_no, col));
        if (!seen.insert(col).second)
          throw InputError(fmt::format("{}:{}: column '{}' appears twice", name, line_no, col));
      }
      continue;
    }
    const auto fields = split_commas(line);
    if (fields.size() != c.columns.size())
      throw InputError(fmt::format("{}:{}: {} fields, but the header has {} columns", name, line_no,
                                   fields.size(), c.columns.size()));
    std::vector<double> row(fields.size());
    for (std::size_t j = 0; j < fields.size(); ++j) {
      const auto& f = fields[j];
      const auto res = std::from_chars(f.data(), f.data() + f.size(), row[j]);
      if (res.ec != std::errc() || res.ptr != f.data() + f.size() || f.empty())
        throw InputError(fmt::format("{}:{}: column '{}': '{}' is not a number", name, line_no,
                                     c.columns[j], f));
      if (!std::isfinite(row[j]))
        throw InputError(fmt::format("{}:{}: column '{}': {} is not a finite number", name,
                                     line_no, c.columns[j], f));
    }
    c.rows.push_back(std::move(row));
  }
  if (c.columns.empty()) throw InputError(fmt::format("{}: no header line and no data", name));
  if (c.rows.empty()) throw InputError(fmt::format("{}: header but no data rows", name));
  return c;
}

CurveFile read_curve_file(const std::string& path) {
  const auto text = read_text_file(path);
  if (!text) throw InputError(fmt::format("{}: cannot open the curve file", path));
  return parse_curve_text(*text, path);
}

namespace {

// The file's text into `out` (a string, or an AtomicTextWriter that writes it as it comes).
template <class Out>
void emit_curve_text(const CurveFile& c, Out& out) {
  for (const auto& [k, v] : c.meta) out += fmt::format("# {}: {}\n", k, v);
  for (std::size_t j = 0; j < c.columns.size(); ++j) {
    if (j) out += ',';
    out += c.columns[j];
  }
  out += '\n';
  // Each value as printf's %.10g (std::to_chars general, precision 10: the same text, formatted
  // in place some three times faster than a string per value).
  char buf[40];
  for (const auto& r : c.rows) {
    for (std::size_t j = 0; j < r.size(); ++j) {
      if (j) out += ',';
      const auto res = std::to_chars(buf, buf + sizeof buf, r[j], std::chars_format::general, 10);
      out.append(buf, res.ptr);
    }
    out += '\n';
  }
}

}  // namespace

std::string format_curve_text(const CurveFile& c) {
  std::string out;
  out.reserve(64 * c.meta.size() + 17 * c.columns.size() * (c.rows.size() + 1));  // one allocation
  emit_curve_text(c, out);
  return out;
}

void write_curve_file(const std::string& path, const CurveFile& c) {
  for (std::size_t i = 0; i < c.rows.size(); ++i)
    if (c.rows[i].size() != c.columns.size())
      throw std::logic_error(fmt::format("curve row {} has {} values for {} columns", i,
                                         c.rows[i].size(), c.columns.size()));
  // The reader refuses NaN and infinity, so writing one would make a file Densa cannot read
  // back: refuse before anything (not even the .part file) is written.
  for (std::size_t i = 0; i < c.rows.size(); ++i)
    for (std::size_t j = 0; j < c.columns.size(); ++j)
      if (!std::isfinite(c.rows[i][j]))
        throw InputError(fmt::format("{}: column '{}', data row {}: {} is not a finite number (a "
                                     "curve file holds finite numbers only); nothing written",
                                     path, c.columns[j], i + 1, c.rows[i][j]));
  // Written as it is formatted: the whole text of a large table (a million cells) never held.
  AtomicTextWriter out(path);
  emit_curve_text(c, out);
  out.commit();
}

}  // namespace densa::io
