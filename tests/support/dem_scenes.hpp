#pragma once
// What the DEM tests share: the paper's sphere radius and materials (Harthong et al. 2009:
// lead and copper) and its set-up, 32 random spheres of R = 0.15 mm in a 1 mm box with walls.
#include "dem/common/material.hpp"
#include "dem/engine/packer.hpp"

namespace densa::test {

inline constexpr double kPaperRadius = 0.15e-3;  // [m]
inline const Material kLead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "test"};
inline const Material kCopper{"copper", 500e6, 3.33, 120e9, 0.34, 8960, "test"};

inline Packing paper_packing(unsigned seed) {
  engine::PackOptions po;
  po.count = 32;
  po.radius = kPaperRadius;
  po.seed = seed;
  return engine::random_packing(po);
}

}  // namespace densa::test
