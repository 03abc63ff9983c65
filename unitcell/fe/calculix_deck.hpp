#pragma once
// The CalculiX input deck of the unit cell: the octant mesh (C3D10), three stiff C3D8 blocks
// driven through the faces, the *PLASTIC table, penalty contact, the density-linear amplitude
// and the *NODE PRINT totals the .dat parser reads. Text only: writing it is the solver run's.
#include <string>

#include "unitcell/fe/fe_model.hpp"
#include "unitcell/fe/octant_mesh.hpp"

namespace densa::unitcell::fe {

std::string calculix_deck(const OctantMesh& mesh, const FeOptions& opt);

}  // namespace densa::unitcell::fe
