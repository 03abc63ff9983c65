#pragma once
// LAMMPS pair style `densa`: Densa's normal contact laws (dem/laws/registry.hpp) between
// spheres, the kernels called through the registry, the material and coefficients resolved by
// the CLI's own code (apps/common_options.hpp):
//
//   pair_style densa LAW [every K] [ghost_diameters G] [max_contacts N]
//   pair_coeff * * [material NAME] [materials FILE] [sigma0_MPa X] [m X] [E_GPa X] [nu X]
//                  [density X] [coeffs FILE] [h_convention delta/2|delta] [rho0 X] [rho_cap X]
//                  [law_param NAME=VALUE] [friction MU]
//
// A law reading the local solid fraction (harthong) needs `every K`: rho_i = (4/3 pi R_i^3) /
// V_i from the power (radical) Voronoi cells of the owned atoms, which each rank computes with
// Densa's tessellation (dem/voronoi) of its owned and ghost atoms, at the first step with a
// contact (as Densa's engine does) and every K steps, scaled with the box in between (densa
// compact --voronoi-every K --no-voronoi-predict). Ghosts get their owner's rho by forward
// communication, so a contact across ranks reads the same (rho_i + rho_j)/2 on both.
// `friction MU` adds densa compact's tangential contact (dem/laws/tangential.hpp: a Mindlin
// spring with Coulomb sliding, its stiffness from the law's contact radius) with its torques;
// it needs `comm_modify vel yes` (the spring reads the ghosts' velocities) and `fix
// nve/sphere` to turn the spheres.
// Needs `units si`, atom_style sphere, `newton off` (each rank keeps its own atoms' contact
// history, apps/lammps/fix_densa_history.hpp).
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "apps/lammps/lammps_headers.hpp"
#include "dem/common/law_model.hpp"
#include "dem/common/material.hpp"

namespace densa::apps::lammps {

class FixDensaHistory;

class PairDensa : public LAMMPS_NS::Pair {
 public:
  explicit PairDensa(LAMMPS_NS::LAMMPS* l);
  ~PairDensa() override;
  void compute(int eflag, int vflag) override;
  void settings(int narg, char** arg) override;
  void coeff(int narg, char** arg) override;
  void init_style() override;
  double init_one(int i, int j) override;

 private:
  template <class L, bool Friction>
  void compute_law(const typename L::template Params<double>& params);
  void refresh_density();
  double tessellate(double layer);
  void summary();
  void allocate();

  std::string law_name_;
  laws::LawKind kind_{};
  bool reads_rho_ = false;
  int every_ = 0;  // tessellate every K steps (0: not given)
  double ghost_diameters_ = 2.0;  // ghost layer for the tessellation, in largest diameters
  int max_contacts_ = 24;
  // This rank's contacts that took a kept state again, and kept states a full row overwrote
  // (each side of a pair counts on its owner's rank).
  long long returned_ = 0, evicted_ = 0;
  bool coeff_set_ = false;
  Material material_;
  LawOptions law_;
  double mu_ = 0.0;      // pair friction (densa compact --friction); 0: frictionless
  double g_star_ = 0.0;  // Mindlin's G* of the material against itself
  double prd_last_[3] = {0.0, 0.0, 0.0};  // the box edges at the last force pass
  std::unique_ptr<LawModel<double>> model_;

  FixDensaHistory* history_ = nullptr;
  double cut_ = 0.0;  // 2 R_max
  // Local density: tessellated once? the box volume then, and rho before the first one.
  bool have_contact_ = false, tessellated_ = false;
  double volume_tessellated_ = 0.0, rho_start_ = 0.0;
  long long capped_ = 0;
  long tessellations_ = 0;
  double tessellation_seconds_ = 0.0;  // this rank's
  std::vector<std::uint8_t> touched_;  // contact slots seen this step, per owned atom
  // Each neighbour-list pair's entry in the history rows of i and (owned) j, -1 for none yet:
  // made at the first pass after a rebuild (whose pass drops the pairs that left the list),
  // valid until the next one (entries are only added in between, at the end of a row).
  std::vector<int> slot_i_, slot_j_;
  bool slots_valid_ = false;
  std::vector<Eigen::Vector3d> centres_;  // owned + ghost atoms, tessellated together
  std::vector<double> radii_;
  std::vector<double> rho_;  // rho of owned and ghost atoms at the last tessellation
  std::vector<int> sites_;  // atom index of each tessellated site
  std::unordered_map<LAMMPS_NS::tagint, std::vector<int>> seen_;  // sites of each atom
  double layer_ = std::numeric_limits<double>::infinity();  // ghosts tessellated: this far out
  double margin_ = 0.0;  // the image layer the last cells needed (power_cells' hint)
  long retries_ = 0;     // tessellations redone with every ghost  // contact evaluations that read rho at its cap (this rank)
};

LAMMPS_NS::Pair* create_pair_densa(LAMMPS_NS::LAMMPS* lmp);

}  // namespace densa::apps::lammps
