#pragma once
// Stage 1 of a step: the neighbour list. Candidate contacts within r_i + r_j + skin (periodic
// images included) and walls within r + skin, rebuilt only when a particle, the walls or the
// cell moved more than half the skin since the last build; contact history carried over.
#include <Eigen/Core>
#include <array>
#include <tuple>
#include <vector>

#include "dem/engine/packer.hpp"
#include "dem/engine/scene.hpp"

namespace densa::engine {

struct NeighbourList {
  std::vector<Contact> contacts;        // sorted (i, j, shift)
  // Frictional scenes (track_springs): each contact's tangential spring, parallel to
  // `contacts` and carried with its history; empty otherwise.
  std::vector<Spring> springs;
  bool track_springs = false;
  // Laws with a per-contact state (track_states): each contact's state, parallel to
  // `contacts` like the springs (a zeroed slot is a new contact); empty otherwise.
  std::vector<laws::StateSlot> states;
  bool track_states = false;
  // The states of pairs that left the list (beyond the skin) with a history, sorted like the
  // contacts; a pair that comes back gets its state again. So a contact's state depends on its
  // pair's motion, not on the skin: a plastic flat outlives the separation (a die of 1000
  // Storakers spheres read mean stresses 0.3 % apart at skins 0.1 and 0.4 when the list
  // forgot them). Their image shifts follow the periodic wrap as the contacts' do.
  struct Retired {
    int i = 0, j = 0;
    std::array<int, 3> shift{0, 0, 0};
    laws::StateSlot state{};
    auto key() const { return std::tie(i, j, shift); }  // Contact's order
    bool operator<(const Retired& o) const { return key() < o.key(); }
    bool operator<(const Contact& c) const { return key() < std::tie(c.i, c.j, c.shift); }
    bool same_pair(const Contact& c) const { return key() == std::tie(c.i, c.j, c.shift); }
  };
  std::vector<Retired> retired;
  long states_returned = 0;  // pairs that came back and took their state from `retired`
  std::vector<Eigen::Vector3d> x_build;  // positions at the last build
  double strain_build = 0.0;            // accumulated boundary strain then
  double skin = 0.0;                    // [m]
  std::vector<double> r_build;          // radii at the last build
  double reach_build = 0.0;             // the largest pair cutoff then: 2 max(r_build) + skin
  double radius_growth = 0.0;           // largest r - r_build now (volume-conserving particles)
  long builds = 0;

  // Rebuilds. Periodic positions are wrapped into the box first (the grid needs it); the
  // contacts' image shifts follow so their history survives, and `carried` (positions kept
  // elsewhere, e.g. at the last tessellation) is shifted with them.
  void build(Particles& p, const Box& box, double strain, int threads,
             std::vector<Eigen::Vector3d>& carried);
  // A particle moved, or the boundary moved (strain since the build x box size), by more than
  // half the skin, the growth of the radii counted as motion.
  bool needs_rebuild(const Particles& p, const Box& box, double strain, int threads) const {
    return needs_rebuild(largest_move_sq(p, threads), box, strain);
  }
  // The same test from the largest |x - x_build|^2, where a pass over the particles has it
  // already (the engine's integration).
  bool needs_rebuild(double largest_move_sq, const Box& box, double strain) const;
  double largest_move_sq(const Particles& p, int threads) const;
  // One particle's |x - x_build|^2, as largest_move_sq reads it.
  double move_sq(const Particles& p, std::size_t i) const { return (p.x[i] - x_build[i]).squaredNorm(); }

 private:
  void carry_history(std::vector<Contact>& fresh, std::vector<Spring>& fresh_springs,
                     std::vector<laws::StateSlot>& fresh_states, std::size_t begin, std::size_t end,
                     std::vector<char>& kept, std::vector<char>& returned) const;
  void retire_states(const std::vector<char>& kept, const std::vector<char>& returned);
  // The last build's list, springs and states, and the search's per-chunk lists: the next
  // build's buffers (the peak is the same two lists as without them; no checkpoint field).
  std::vector<Contact> spare_contacts_;
  std::vector<Spring> spare_springs_;
  std::vector<laws::StateSlot> spare_states_;
  std::vector<std::vector<Contact>> parts_;
  // The build's per-particle scratch, kept so that each thread writes its share where it
  // wrote it last build, in its own cache (fresh vectors are zeroed by the calling thread, and
  // the other thread's writes then fetch the lines from its core).
  struct Scratch {
    std::vector<std::array<int, 3>> wrap;  // periods added to each position
    std::vector<int> cell, order;          // each particle's cell; the particles by cell
    std::vector<Eigen::Vector3d> xs;       // centres by cell
    std::vector<double> rs;                // radii by cell
    std::vector<std::vector<int>> counts;  // per group: its particles in each cell
  } scratch_;
};

// Checkpoint fields, field by field (no padding bytes in the file).
template <class A>
void serialize(A& ar, NeighbourList::Retired& e) {
  ar.field(e.i);
  ar.field(e.j);
  ar.field(e.shift);
  ar.field(e.state);
}

// Particles in layers across the longest axis, each in 2-D Morton order (see neighbours.cpp).
std::vector<int> spatial_order(const Packing& p);

}  // namespace densa::engine
