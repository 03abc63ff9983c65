#pragma once
// Inputs of `densa validate`, already parsed: the CLI (apps/cmd_validate.cpp) fills them, the
// pipeline (run_validation) reads them.
#include <string>
#include <vector>

#include "dem/common/material.hpp"

namespace densa::apps::validate {

struct ValidationOptions {
  Material material;               // resolved and validated
  std::string reference_material;  // the name the FE references must carry (the --material
                                   // name: a material modified on the command line keeps it)
  std::vector<std::string> data;   // reference curves; empty: default_reference_files()
  int seeds = 3;                   // random packings per law and path
  int count = 32;                  // spheres per random packing
  double radius_mm = 0.15;
  double box_mm = 1.0;             // cubic box edge, six walls
  int large = 0;                   // > 0: also an isostatic periodic packing of this many
  double rho_max = 0.95;
  // The fitted law with volume-conserving particles: fitted on the lateral stress too, with
  // its surface fraction, and run so in the lattices and the random packings.
  bool volume_conserving = false;
  double strain_per_step = 2e-6;   // random packings (the lattices and the large run use their own)
  // The frictional die: single-action press cycles of the random packings with the fitted law,
  // particle friction `friction`, die-wall friction 0 and `wall_friction`.
  double friction = 0.3, wall_friction = 0.3;
  std::vector<double> densities{0.7, 0.8, 0.85, 0.9, 0.95};  // where the DEM is compared
  std::string out = "out/validate";
  std::string command_line;        // recorded in every file

  // Throws InputError naming the field (its CLI option) and the allowed range.
  void validate() const;
};

}  // namespace densa::apps::validate
