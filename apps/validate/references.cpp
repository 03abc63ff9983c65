#include "apps/validate/references.hpp"

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <optional>
#include <tuple>

#include "dem/common/error.hpp"
#include "dem/io/material_db.hpp"

namespace densa::apps::validate {
namespace {

std::string files_given(const std::vector<fit::ReferenceCurve>& curves) {
  std::string s;
  for (const auto& c : curves) s += (s.empty() ? "" : ", ") + c.file;
  return s.empty() ? "none" : s;
}

std::size_t pick(const std::vector<fit::ReferenceCurve>& curves, PathKind path,
                 const char* role, const std::string& material) {
  std::optional<std::size_t> found;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    if (curves[i].path != path || curves[i].lattice != unitcell::Lattice::sc) continue;
    if (found)
      throw InputError(fmt::format("two {} sc reference curves of '{}': {} and {} (give one)",
                                   role, material, curves[*found].file, curves[i].file));
    found = i;
  }
  if (!found)
    throw InputError(fmt::format("no {0} reference curve for '{1}' (metadata 'material: {1}', "
                                 "'lattice: sc', 'path: {0}') among the files given: {2}",
                                 role, material, files_given(curves)));
  return *found;
}

}  // namespace

ReferenceRoles select_references(const std::vector<fit::ReferenceCurve>& curves,
                                 const std::string& material) {
  for (const auto& c : curves)
    if (c.material.name != material)
      throw InputError(fmt::format("{}: reference curve of material '{}', not of --material '{}'",
                                   c.file, c.material.name, material));
  return {pick(curves, PathKind::isostatic, "isostatic", material),
          pick(curves, PathKind::die, "die", material)};
}

void sort_references(std::vector<fit::ReferenceCurve>& curves) {
  std::stable_sort(curves.begin(), curves.end(), [](const auto& a, const auto& b) {
    return std::tie(a.lattice, a.path, a.file) < std::tie(b.lattice, b.path, b.file);
  });
}

std::vector<std::string> default_reference_files(const std::string& material) {
  const auto dir = std::filesystem::path(io::default_materials_path()).parent_path() / "fe";
  std::vector<std::string> files;
  for (const char* path : {"isostatic", "die"})
    files.push_back((dir / fmt::format("{}_sc_{}.csv", material, path)).string());
  return files;
}

}  // namespace densa::apps::validate
