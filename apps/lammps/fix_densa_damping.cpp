#include "apps/lammps/fix_densa_damping.hpp"

#include <cmath>
#include <string>


namespace densa::apps::lammps {

FixDensaDamping::FixDensaDamping(LAMMPS_NS::LAMMPS* l, int narg, char** arg) : Fix(l, narg, arg) {
  if (narg != 4) error->all(FLERR, std::string("fix densa/damping: give ALPHA, the Cundall local damping in [0, 1)"));
  alpha_ = LAMMPS_NS::utils::numeric(FLERR, arg[3], false, lmp);
  if (!(alpha_ >= 0.0 && alpha_ < 1.0))
    error->all(FLERR, fmt::format("fix densa/damping: ALPHA = {} is outside [0, 1)", alpha_));
}

int FixDensaDamping::setmask() { return LAMMPS_NS::FixConst::POST_FORCE; }

void FixDensaDamping::post_force(int) {
  double** f = atom->f;
  double** v = atom->v;
  const int* mask = atom->mask;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    for (int a = 0; a < 3; ++a)
      if (v[i][a] != 0.0) f[i][a] -= alpha_ * std::abs(f[i][a]) * (v[i][a] > 0.0 ? 1.0 : -1.0);
  }
  // The torques too, against the angular velocities (as the engine damps them, with friction).
  if (!atom->torque_flag || !atom->omega_flag) return;
  double** t = atom->torque;
  double** w = atom->omega;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    for (int a = 0; a < 3; ++a)
      if (w[i][a] != 0.0) t[i][a] -= alpha_ * std::abs(t[i][a]) * (w[i][a] > 0.0 ? 1.0 : -1.0);
  }
}

}  // namespace densa::apps::lammps
