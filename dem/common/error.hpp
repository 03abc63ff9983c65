#pragma once
// Errors the user can act on: bad input (a file, a line, a field, an allowed range) and
// simulations that stop with a diagnostic. The CLI prints what() and exits non-zero.
#include <stdexcept>
#include <string>

namespace densa::inline common {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace densa::inline common
