#pragma once
// Per-atom data of pair style densa that must travel with an atom between MPI ranks: its local
// solid fraction at the last tessellation and the history of each of its contacts (partner tag
// and the law's State, e.g. Harthong's h_max, F_max, k_floor). Created by the pair style (id
// DENSA_HISTORY), never by a user.
//
// Each atom keeps its own contacts, written by its owner only: with `newton off` a contact
// between two ranks is evaluated on both (each for its own atom), from the same positions and
// rho, so the two copies of its state stay equal; a contact within a rank updates both atoms'
// rows. The row migrates with the atom (pack_exchange), so no rank ever needs a ghost's history.
#include <functional>
#include <vector>

#include "apps/lammps/lammps_headers.hpp"

namespace densa::apps::lammps {

class FixDensaHistory : public LAMMPS_NS::Fix {
 public:
  // Row layout: [0] rho at the last tessellation, [1] number of contacts, then `slots` entries
  // of `entry` doubles each: partner tag, then the law's state.
  static constexpr int kHeader = 2;

  FixDensaHistory(LAMMPS_NS::LAMMPS* l, int narg, char** arg);
  ~FixDensaHistory() override;
  int setmask() override { return 0; }
  void post_run() override {
    if (on_post_run) on_post_run();
  }
  std::function<void()> on_post_run;  // the pair style's end-of-run summary
  // The pair style's own state (whether it has tessellated, the box then, ...), written into
  // a restart file beside the rows, and read back into `restored_pair_state`.
  std::function<std::vector<double>()> pair_state;
  std::vector<double> restored_pair_state;

  // Sets the row shape (state doubles per contact, contacts per atom); keeps the rows when the
  // shape is unchanged (a second `run`, or rows read from a restart file), clears them
  // otherwise; returns whether it cleared rows read from a restart file.
  bool shape(int state_doubles, int slots);
  int width() const { return width_; }
  int entry() const { return entry_; }
  int slots() const { return slots_; }
  double* row(int i) { return data_.data() + static_cast<std::size_t>(i) * width_; }

  // Restart files (write_restart, read_restart): each atom's row with the row shape, and the
  // pair style's state. The pair style creates this fix again under the same ID at its first
  // run, which hands it the rows back (LAMMPS's per-atom fix restart).
  void write_restart(FILE* fp) override;
  void restart(char* buf) override;
  int pack_restart(int i, double* buf) override;
  void unpack_restart(int nlocal, int nth) override;
  int size_restart(int i) override;
  int maxsize_restart() override;

  void grow_arrays(int nmax) override;
  void copy_arrays(int i, int j, int delflag) override;
  void set_arrays(int i) override;
  int pack_exchange(int i, double* buf) override;
  int unpack_exchange(int nlocal, double* buf) override;
  // rho of the atoms to their ghosts (the contact's rho is the mean of its two atoms').
  int pack_forward_comm(int n, int* list, double* buf, int pbc_flag, int* pbc) override;
  void unpack_forward_comm(int n, int first, double* buf) override;
  double memory_usage() override;

 private:
  void reshape(int entry, int slots);  // the rows cleared, in the new shape

  int entry_ = 1, slots_ = 0, width_ = kHeader;
  int rows_ = 0;
  bool restored_rows_ = false;  // rows read from a restart file, not yet shaped by the pair
  std::vector<double> data_;
};

}  // namespace densa::apps::lammps
