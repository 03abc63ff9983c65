#pragma once
// Packing files: one sphere per line, "x y z r" in metres, '#' header lines first:
//   # densa packing
//   # box: xmin ymin zmin xmax ymax zmax
//   # periodic: 0 0 0
//   # seed: 1
// YADE's text export/import (yade.export.text / ymport.text) uses the same "x y z r" lines
// with '#' comments, so files go both ways; a file without a '# box:' line takes the bounding
// box of the spheres (walls).
#include <string>

#include "dem/io/provenance.hpp"
#include "dem/common/packing.hpp"

namespace densa::io {

// Reads and validates; throws InputError naming the file, line and field.
Packing read_packing_file(const std::string& path);
Packing parse_packing_text(const std::string& text, const std::string& name);
void write_packing_file(const std::string& path, const Packing& p, const Meta& provenance);

}  // namespace densa::io
