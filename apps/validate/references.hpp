#pragma once
// Which FE reference curve each DEM comparison uses, chosen by the curves' metadata (material,
// lattice, path), never by the order of --data.
#include <string>
#include <vector>

#include "fit/reference_curve.hpp"

namespace densa::apps::validate {

struct ReferenceRoles {
  std::size_t isostatic = 0, die = 0;  // indices into the curves given
};

// Every curve must be of `material` (InputError naming its file, its material and `material`).
// Each role takes the one SC curve of its path; none, or two, is an InputError naming the role
// and the files given. Curves of other lattices are allowed (the fit uses them) but never chosen.
ReferenceRoles select_references(const std::vector<fit::ReferenceCurve>& curves,
                                 const std::string& material);

// Sorts the curves by lattice, path (isostatic first) and file name, so that the fit, which sums
// over them in order, gives the same coefficients to the last bit whatever the order of --data
// (round-off in the fit grows into visibly different DEM runs).
void sort_references(std::vector<fit::ReferenceCurve>& curves);

// datasets/fe/<material>_sc_isostatic.csv and ..._die.csv next to the shipped materials file.
std::vector<std::string> default_reference_files(const std::string& material);

}  // namespace densa::apps::validate
