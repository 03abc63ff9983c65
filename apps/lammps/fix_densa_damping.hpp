#pragma once
// fix ID group densa/damping ALPHA: Cundall's local damping, as Densa's engine applies it
// (densa compact --damping ALPHA): each force component is reduced by ALPHA |F_a| in the
// direction of the velocity component, F_a -= ALPHA |F_a| sign(v_a), and each torque component
// alike against the angular velocity (friction: the engine damps the rotation too). Applied after the pair
// forces (post_force), so with velocity Verlet the half-step velocity it reads and the damped
// force both kicks use are those of Densa's semi-implicit Euler step. LAMMPS 20220106 has no
// such fix (fix viscous is linear in v).
#include "apps/lammps/lammps_headers.hpp"

namespace densa::apps::lammps {

class FixDensaDamping : public LAMMPS_NS::Fix {
 public:
  FixDensaDamping(LAMMPS_NS::LAMMPS* l, int narg, char** arg);
  int setmask() override;
  void setup(int vflag) override { post_force(vflag); }
  void post_force(int vflag) override;

 private:
  double alpha_ = 0.0;
};

}  // namespace densa::apps::lammps
