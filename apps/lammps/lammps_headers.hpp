#pragma once
// The LAMMPS headers Densa's styles use. liblammps 20220106 was built with its bundled fmt
// (fmt::v7_lmp, not installed); its error.h and utils.h name fmt::make_args_checked in
// templates we never instantiate, and the system fmt 9 no longer has it. A declaration lets
// them parse; only the std::string overloads (Error::all(file, line, message)) are called, the
// messages formatted here with the system fmt.
#include <fmt/format.h>

namespace fmt {
template <typename... Args, typename S>
format_args make_args_checked(const S&, const Args&...);
}  // namespace fmt

#include "atom.h"      // IWYU pragma: export
#include "comm.h"      // IWYU pragma: export
#include "compute.h"   // IWYU pragma: export
#include "domain.h"    // IWYU pragma: export
#include "error.h"     // IWYU pragma: export
#include "fix.h"       // IWYU pragma: export
#include "force.h"     // IWYU pragma: export
#include "memory.h"    // IWYU pragma: export
#include "modify.h"    // IWYU pragma: export
#include "neigh_list.h"  // IWYU pragma: export
#include "neighbor.h"  // IWYU pragma: export
#include "pair.h"      // IWYU pragma: export
#include "update.h"    // IWYU pragma: export
#include "utils.h"     // IWYU pragma: export
