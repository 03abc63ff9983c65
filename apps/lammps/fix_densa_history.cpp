#include "apps/lammps/fix_densa_history.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>


namespace densa::apps::lammps {

FixDensaHistory::FixDensaHistory(LAMMPS_NS::LAMMPS* l, int narg, char** arg)
    : Fix(l, narg, arg) {
  maxexchange = width_;
  comm_forward = 1;
  restart_global = 1;
  restart_peratom = 1;
  grow_arrays(atom->nmax);
  atom->add_callback(LAMMPS_NS::Atom::GROW);
  atom->add_callback(LAMMPS_NS::Atom::RESTART);
  for (int i = 0; i < atom->nlocal; ++i) set_arrays(i);
}

FixDensaHistory::~FixDensaHistory() {
  atom->delete_callback(id, LAMMPS_NS::Atom::GROW);
  atom->delete_callback(id, LAMMPS_NS::Atom::RESTART);
}

bool FixDensaHistory::shape(int state_doubles, int slots) {
  const int entry = 1 + state_doubles;
  const bool restored = restored_rows_;
  restored_rows_ = false;
  if (entry == entry_ && slots == slots_) return false;
  reshape(entry, slots);
  return restored;
}

void FixDensaHistory::reshape(int entry, int slots) {
  entry_ = entry;
  slots_ = slots;
  width_ = kHeader + slots * entry;
  maxexchange = width_;
  data_.assign(static_cast<std::size_t>(rows_) * width_, 0.0);
}

// Global: the pair style's state, on rank 0 (its size in bytes first, as LAMMPS reads it).
void FixDensaHistory::write_restart(FILE* fp) {
  const std::vector<double> state = pair_state ? pair_state() : std::vector<double>{};
  if (comm->me != 0) return;
  const int bytes = static_cast<int>((state.size() + 1) * sizeof(double));
  const double n = static_cast<double>(state.size());
  std::fwrite(&bytes, sizeof(int), 1, fp);
  std::fwrite(&n, sizeof(double), 1, fp);
  std::fwrite(state.data(), sizeof(double), state.size(), fp);
}

void FixDensaHistory::restart(char* buf) {
  const auto* d = reinterpret_cast<const double*>(buf);
  restored_pair_state.assign(d + 1, d + 1 + static_cast<int>(d[0]));
}

// Per atom: [count, entry, slots, the row's header and its n entries] (count includes itself).
int FixDensaHistory::pack_restart(int i, double* buf) {
  const double* r = row(i);
  const int n = kHeader + static_cast<int>(r[1]) * entry_;
  buf[0] = 3 + n;
  buf[1] = entry_;
  buf[2] = slots_;
  std::copy(r, r + n, buf + 3);
  return 3 + n;
}

void FixDensaHistory::unpack_restart(int nlocal, int nth) {
  double** extra = atom->extra;
  int m = 0;  // this fix's values among the atom's (each fix's start with their count)
  for (int k = 0; k < nth; ++k) m += static_cast<int>(extra[nlocal][m]);
  const double* v = extra[nlocal] + m;
  const int entry = static_cast<int>(v[1]), slots = static_cast<int>(v[2]);
  if (entry != entry_ || slots != slots_) reshape(entry, slots);  // the first atom: the file's shape
  if (nlocal >= rows_) grow_arrays(nlocal + 1);
  double* r = row(nlocal);
  std::fill(r, r + width_, 0.0);
  std::copy(v + 3, v + static_cast<int>(v[0]), r);
  restored_rows_ = true;
}

int FixDensaHistory::size_restart(int i) { return 3 + kHeader + static_cast<int>(row(i)[1]) * entry_; }

int FixDensaHistory::maxsize_restart() { return 3 + width_; }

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
