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
#include <string_view>

#include "dem/io/provenance.hpp"
#include "dem/common/packing.hpp"

namespace densa::io {

// Reads and validates (Packing::validate, overlap_tol); throws InputError naming the file, line
// and field. A tessellation reads compacted packings too: overlap_tol = Packing::kAnyOverlap.
Packing read_packing_file(const std::string& path, double overlap_tol = 1e-3);
Packing parse_packing_text(std::string_view text, const std::string& name, double overlap_tol = 1e-3);
void write_packing_file(const std::string& path, const Packing& p, const Meta& provenance);

}  // namespace densa::io
