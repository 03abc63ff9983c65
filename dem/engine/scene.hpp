#pragma once
// The engine's plain data, struct of arrays (style.md 6): particles, the box, the contacts with
// their history. The stages (neighbours.hpp, local_density.hpp, engine.cpp) are free functions
// or small types working on them.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <tuple>
#include <vector>

#include "dem/laws/law.hpp"
#include "dem/common/periodic_cell.hpp"

namespace densa::engine {

// Six doubles of one particle (force and torque, or v and w) in a cache line of their own: a
// row written or read by the force pass touches one line, never two.
struct alignas(64) Row6 : std::array<double, 8> {};
inline constexpr std::size_t kRowStride = 8;  // doubles from one row to the next

struct Particles {
  std::vector<Eigen::Vector3d> x, v;
  std::vector<double> r, m;
  // Rotation, only in frictional scenes (empty otherwise): angular velocity [rad/s], moment of
  // inertia 2/5 m r^2 [kg m^2] and its inverse (a product, not a division, in every step's
  // rotation). Forces, torques and stiffnesses live in the force pass's buffers (engine.cpp).
  std::vector<Eigen::Vector3d> w;
  std::vector<double> inertia, inv_inertia;
  // v and w of each particle side by side, copied after every integration: what the
  // tangential pass reads, one cache line a particle instead of two.
  std::vector<Row6> vw;
  std::vector<double> r0;         // solid radius: the volume 4/3 pi r0^3 (r grows from it when
                                  // particles conserve their volume, r = r0 otherwise)
  std::vector<int> original;      // input index of each (spatially sorted) particle
  double r_min = 0.0, r_max = 0.0;

  int size() const { return static_cast<int>(x.size()); }
  // What hooks and outputs see: the input order.
  template <class V>
  V in_input_order(const V& values) const {
    V out(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) out[original[i]] = values[i];
    return out;
  }
};

// The box: six walls, or periodic along every axis.
struct Box {
  Eigen::Vector3d lo{0, 0, 0}, hi{1, 1, 1};
  std::array<bool, 3> periodic{};
  bool is_periodic = false;

  Eigen::Vector3d size() const { return hi - lo; }
  double volume() const { return size().prod(); }
  PeriodicCell cell() const { return {lo, size(), Eigen::Vector3d::Zero()}; }
};

// Per-contact history: the last overlap and force for the contact work (trapezoid in delta).
// The law's state (a law with one: Storakers, Harthong) and the tangential spring of frictional
// scenes are not here but beside the list (NeighbourList::states, ::springs): a Hertz run
// streams 48 bytes a contact, not 80 (the rebuild writes them, the force pass reads them).
struct ContactHistory {
  // What last_delta holds: nothing yet (a new contact), the last step's overlap, or, for a pair
  // of a law free when open that was certainly apart, its squared centre distance: the overlap
  // r_i + r_j - sqrt(d2) is taken only if the pair closes, not each step it stays apart.
  enum class Last : std::uint8_t { none, overlap, distance_sq };
  double last_delta = 0.0, last_force = 0.0;
  Last last = Last::none;
};

using Spring = std::array<double, 3>;  // the tangential spring xi of one contact [m]
static_assert(sizeof(ContactHistory) == 24);

struct Contact {
  int i = 0, j = 0;                   // particles; j < 0: wall -(j + 1) in 0..5
  std::array<int, 3> shift{0, 0, 0};  // periodic image of j: x_j + shift * L
  ContactHistory history;
  bool operator<(const Contact& o) const {
    return std::tie(i, j, shift) < std::tie(o.i, o.j, o.shift);
  }
  bool same_pair(const Contact& o) const { return i == o.i && j == o.j && shift == o.shift; }
};

// Checkpoint fields (dem/io/checkpoint.hpp), field by field: no padding bytes in the file.
template <class A>
void serialize(A& ar, Contact& c) {
  ar.field(c.i);
  ar.field(c.j);
  ar.field(c.shift);
  ar.field(c.history.last_delta);
  ar.field(c.history.last_force);
  ar.field(c.history.last);
}

}  // namespace densa::engine
