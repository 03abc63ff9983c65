#include "apps/lammps/fix_densa_history.hpp"

#include <algorithm>
#include <cstring>


namespace densa::apps::lammps {

FixDensaHistory::FixDensaHistory(LAMMPS_NS::LAMMPS* l, int narg, char** arg)
    : Fix(l, narg, arg) {
  maxexchange = width_;
  comm_forward = 1;
  grow_arrays(atom->nmax);
  atom->add_callback(LAMMPS_NS::Atom::GROW);
  for (int i = 0; i < atom->nlocal; ++i) set_arrays(i);
}

FixDensaHistory::~FixDensaHistory() { atom->delete_callback(id, LAMMPS_NS::Atom::GROW); }

void FixDensaHistory::shape(int state_doubles, int slots) {
  const int entry = 1 + state_doubles;
  if (entry == entry_ && slots == slots_) return;
  entry_ = entry;
  slots_ = slots;
  width_ = kHeader + slots * entry;
  maxexchange = width_;
  data_.assign(static_cast<std::size_t>(rows_) * width_, 0.0);
}

void FixDensaHistory::grow_arrays(int nmax) {
  rows_ = std::max(rows_, nmax);
  data_.resize(static_cast<std::size_t>(rows_) * width_, 0.0);
}

void FixDensaHistory::copy_arrays(int i, int j, int /*delflag*/) {
  std::memmove(row(j), row(i), sizeof(double) * width_);
}

void FixDensaHistory::set_arrays(int i) { std::fill(row(i), row(i) + width_, 0.0); }

int FixDensaHistory::pack_exchange(int i, double* buf) {
  // Only the contacts in use: the header and n entries.
  const double* r = row(i);
  const int n = kHeader + static_cast<int>(r[1]) * entry_;
  std::copy(r, r + n, buf);
  return n;
}

int FixDensaHistory::unpack_exchange(int nlocal, double* buf) {
  if (nlocal >= rows_) grow_arrays(nlocal + 1);
  double* r = row(nlocal);
  std::fill(r, r + width_, 0.0);
  const int n = kHeader + static_cast<int>(buf[1]) * entry_;
  std::copy(buf, buf + n, r);
  return n;
}

int FixDensaHistory::pack_forward_comm(int n, int* list, double* buf, int, int*) {
  for (int k = 0; k < n; ++k) buf[k] = row(list[k])[0];
  return n;
}

void FixDensaHistory::unpack_forward_comm(int n, int first, double* buf) {
  if (first + n > rows_) grow_arrays(first + n);
  for (int k = 0; k < n; ++k) row(first + k)[0] = buf[k];
}

double FixDensaHistory::memory_usage() { return sizeof(double) * static_cast<double>(data_.size()); }

}  // namespace densa::apps::lammps
