// densa-lammps: LAMMPS (the Debian liblammps, 20220106, which has no PLUGIN package) with
// Densa's styles registered by the program that opens it. Same command line as lmp:
//   densa-lammps -in in.lmp                 mpirun -np 4 densa-lammps -in in.lmp
// Styles: pair_style densa (pair_densa.hpp), fix densa/damping (fix_densa_damping.hpp); the
// pair style's per-atom history DENSA/HISTORY is internal.
#include <cstdio>
#include <exception>

#include <malloc.h>
#include <mpi.h>

#include "apps/lammps/lammps_headers.hpp"
#include "input.h"
#include "lammps.h"

#include "apps/lammps/fix_densa_damping.hpp"
#include "apps/lammps/fix_densa_history.hpp"
#include "apps/lammps/pair_densa.hpp"

namespace {
template <class F>
LAMMPS_NS::Fix* create_fix(LAMMPS_NS::LAMMPS* lmp, int narg, char** arg) {
  return new F(lmp, narg, arg);
}
}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  // Each tessellation builds and frees a CGAL triangulation (tens of MB). glibc's adaptive mmap
  // threshold is off in this process (something at start-up sets it), so that memory went back
  // to the system and was page-faulted in again every time: 1.5x the tessellation's time
  // (4000 spheres, 97 against 63 ms). Kept in the heap instead, as in densa compact.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  int status = 0;
  try {
    auto* lmp = new LAMMPS_NS::LAMMPS(argc, argv, MPI_COMM_WORLD);
    namespace dl = densa::apps::lammps;
    (*lmp->force->pair_map)["densa"] = &dl::create_pair_densa;
    (*lmp->modify->fix_map)["densa/damping"] = &create_fix<dl::FixDensaDamping>;
    (*lmp->modify->fix_map)["DENSA/HISTORY"] = &create_fix<dl::FixDensaHistory>;
    lmp->input->file();
    delete lmp;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "densa-lammps: %s\n", e.what());
    status = 1;
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  MPI_Finalize();
  return status;
}
