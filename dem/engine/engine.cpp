// The compaction: run_compaction chooses the law and whether the scene has friction once and
// runs Compaction<Law, Friction>, whose run() is the sequence of a step's stages, one member
// function each (engine.hpp lists them).
#include "dem/engine/engine.hpp"

#include <Eigen/Geometry>  // cross products of the torques
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <fmt/format.h>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>

#include "dem/common/truncated_sphere.hpp"
#include "dem/common/error.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/engine/local_density.hpp"
#include "dem/engine/neighbours.hpp"
#include "dem/engine/tangential_lanes.hpp"
#include "dem/common/parallel.hpp"
#include "dem/laws/tangential.hpp"

namespace densa::engine {
namespace {

constexpr const char* kCheckpointMagic = "DENSACK9";  // 9: the states of pairs that left the list

// What the force pass accumulates; one per thread when the pass is split (cache-line aligned:
// two threads' sums must not share a line).
using ForceTorque = Row6;  // a particle's force and torque, side by side

// Rows in blocks of this many for the flags of the rows a force-pass thread touches beyond its
// own (the layers next to its slab: a few contiguous blocks).
constexpr std::size_t kRowBlock = 32;

struct alignas(64) ForceSums {
  std::vector<Eigen::Vector3d> f;   // frictionless scenes
  std::vector<ForceTorque> ft;      // frictional scenes: one row a particle, one line to write
  std::vector<double> stiffness;
  std::array<double, 6> wall_force{};
  std::array<std::array<double, 3>, 6> wall_shear{};  // tangential force on each wall [N]
  std::array<double, 3> love_weber{};
  double contact_work = 0.0, friction_work = 0.0;
  int pair_contacts = 0;
  long capped = 0;  // contacts that read rho at the law's cap
  std::unique_ptr<struct FrictionScratch> scratch;  // the frictional pass's chunk buffers
  // The rows a thread's contacts can touch zeroed: its own, [first, own_end) (a thread whose
  // contacts start at particle `first` touches no row below it: j >= i in the half list), and
  // of the rows after them the blocks `beyond` flags (all of them if it is empty). Rows not
  // zeroed are not read.
  void reset(std::size_t n, bool friction, std::size_t first, std::size_t own_end, const std::vector<char>& beyond) {
    if (friction)
      ft.resize(n);
    else
      f.resize(n);
    stiffness.resize(n);
    auto zero = [&](std::size_t b, std::size_t e) {
      if (friction)
        for (std::size_t i = b; i < e; ++i) ft[i].fill(0.0);
      else
        std::fill(f.begin() + static_cast<std::ptrdiff_t>(b), f.begin() + static_cast<std::ptrdiff_t>(e),
                  Eigen::Vector3d::Zero());
      std::fill(stiffness.begin() + static_cast<std::ptrdiff_t>(b), stiffness.begin() + static_cast<std::ptrdiff_t>(e), 0.0);
    };
    if (beyond.empty()) {
      zero(first, n);
    } else {
      zero(first, own_end);
      for (std::size_t k = own_end / kRowBlock; k < beyond.size(); ++k)  // none flagged below own_end
        if (beyond[k]) zero(std::max(own_end, k * kRowBlock), std::min(n, (k + 1) * kRowBlock));
    }
    wall_force.fill(0.0);
    wall_shear = {};
    love_weber.fill(0.0);
    contact_work = friction_work = 0.0;
    pair_contacts = 0;
    capped = 0;
  }
};

// Boundary loads and the energy bookkeeping of the last step.
struct Tallies {
  std::array<double, 6> wall_force{};  // xlo, xhi, ylo, yhi, zlo, zhi [N]
  std::array<std::array<double, 3>, 6> wall_shear{};  // tangential force on each wall [N]
  std::array<double, 3> love_weber{};  // sum f_a d_a over contacts [N m]
  double contact_work = 0.0, damping_work = 0.0, wall_work = 0.0;  // [J]
  double friction_work = 0.0;  // [J], part of contact_work
  int pair_contacts = 0;
  long capped = 0;
};

// Where the run is: step, time, step size, accumulated strain of the loaded axes.
struct Clock {
  long step = 0;
  double time = 0.0, dt = 0.0, next_output = 0.0, strain = 0.0;
  bool have_contact = false;
  Phase phase = Phase::compress;
  long phase_start = 0;     // step the phase began
  double phase_peak = 0.0;  // force on the walls the phase draws back, at its start [N]
};

// A pair contact's branch vector, from i to j's periodic image (L: the box edges).
[[gnu::always_inline]] inline Eigen::Vector3d branch_vector(const Particles& p, const Eigen::Vector3d& L,
                                                          const Contact& c) {
  return p.x[c.j] + Eigen::Vector3d(c.shift[0] * L[0], c.shift[1] * L[1], c.shift[2] * L[2]) - p.x[c.i];
}

// A contact's overlap at its last step, from its squared distance then if that is what it kept
// (ContactHistory::Last; radii fixed): the same bits as the overlap computed then.
inline double last_overlap(const Particles& p, const Contact& c) {
  const auto& h = c.history;
  return h.last == ContactHistory::Last::distance_sq ? (p.r[c.i] + p.r[c.j]) - std::sqrt(h.last_delta) : h.last_delta;
}

// A wall contact (c.j < 0): the centre's distance to the wall and the unit normal from the
// particle towards it.
struct WallSide {
  int axis;
  double gap;
  Eigen::Vector3d n;
};
inline WallSide wall_side(const Particles& p, const Box& box, const Contact& c) {
  const int w = -c.j - 1, axis = w / 2;
  WallSide s{axis, (w % 2 == 0) ? p.x[c.i][axis] - box.lo[axis] : box.hi[axis] - p.x[c.i][axis],
             Eigen::Vector3d::Zero()};
  s.n[axis] = (w % 2 == 0) ? -1.0 : 1.0;
  return s;
}

// Adds v to the components [at, at + 3) of a force-and-torque row.
inline void add3(ForceTorque& row, int at, const Eigen::Vector3d& v) {
  row[at] += v[0];
  row[at + 1] += v[1];
  row[at + 2] += v[2];
}

// Cundall's local damping of a force (or torque) f on a body moving at v: c |f| sign(v), none
// at rest, the sign as a number so that SIMD lanes need no branch (c = 0 gives -0 for v < 0,
// which leaves f - damp the same).
[[gnu::always_inline]] inline double cundall_damping(double c, double f, double v) {
  return c * std::abs(f) * ((v > 0.0 ? 1.0 : 0.0) - (v < 0.0 ? 1.0 : 0.0));
}

// One component of the integration: semi-implicit Euler with Cundall's local damping. Returns
// the new velocity; adds the damping's work. The loops below run it in SIMD lanes: the
// particles' updates are independent (the scalar loop was bound by the latency of their
// divisions).
[[gnu::always_inline]] inline double damped_velocity(double v_old, double f, double mass, double dt, double c,
                                                     double& work) {
  const double damp = cundall_damping(c, f, v_old);
  const double v_new = v_old + (f - damp) / mass * dt;
  work += damp * 0.5 * (v_old + v_new) * dt;
  return v_new;
}

// Frictionless particles of one mass: x, v and f as flat arrays of n components. Each returns
// the damping's work, summed lane by lane (its last bits in another order: the only number the
// lanes change), and whether every position is finite (x 0 is 0 for a finite x, NaN otherwise).
double integrate_equal_masses(double* __restrict x, double* __restrict v, const double* __restrict f,
                              std::size_t n, double mass, double dt, double c, bool& finite) {
  double work = 0.0, nan_if_not_finite = 0.0;
#pragma omp simd reduction(+ : work, nan_if_not_finite)
  for (std::size_t k = 0; k < n; ++k) {
    v[k] = damped_velocity(v[k], f[k], mass, dt, c, work);
    x[k] += v[k] * dt;
    nan_if_not_finite += x[k] * 0.0;
  }
  finite = nan_if_not_finite == 0.0;
  return work;
}

// Frictionless particles of their own masses m (polydisperse packings).
double integrate_particles(double* __restrict x, double* __restrict v, const double* __restrict f,
                           const double* __restrict m, std::size_t n, double dt, double c, bool& finite) {
  double work = 0.0, nan_if_not_finite = 0.0;
#pragma omp simd reduction(+ : work, nan_if_not_finite)
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      v[3 * i + a] = damped_velocity(v[3 * i + a], f[3 * i + a], m[i], dt, c, work);
      x[3 * i + a] += v[3 * i + a] * dt;
      nan_if_not_finite += x[3 * i + a] * 0.0;
    }
  finite = nan_if_not_finite == 0.0;
  return work;
}

// Frictional particles: positions and velocities from the force of each (force, torque) row
// ft, angular velocities from its torque (the same damping on them, 1/I a product), and the
// (v, w) rows the tangential pass reads, written as they are updated.
double integrate_rotating(double* __restrict x, double* __restrict v, double* __restrict w,
                          const double* __restrict ft, double* __restrict vw, const double* __restrict m,
                          const double* __restrict inv_inertia, std::size_t n, double dt, double c,
                          bool& finite) {
  double work = 0.0, nan_if_not_finite = 0.0;
#pragma omp simd reduction(+ : work, nan_if_not_finite)
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      v[3 * i + a] = vw[kRowStride * i + a] = damped_velocity(v[3 * i + a], ft[kRowStride * i + a], m[i], dt, c, work);
      x[3 * i + a] += v[3 * i + a] * dt;
      nan_if_not_finite += x[3 * i + a] * 0.0;
      const double tq = ft[kRowStride * i + 3 + a], w_old = w[3 * i + a];
      const double damp_w = cundall_damping(c, tq, w_old);
      const double w_new = w_old + (tq - damp_w) * inv_inertia[i] * dt;
      w[3 * i + a] = vw[kRowStride * i + 3 + a] = w_new;
      work += damp_w * 0.5 * (w_old + w_new) * dt;
    }
  finite = nan_if_not_finite == 0.0;
  return work;
}

// x_a -> lo_a + (x_a - lo_a) lambda_a for every axis of n positions (flat), in SIMD lanes.
void remap_every_axis(double* __restrict x, std::size_t n, const Eigen::Vector3d& lo,
                      const std::array<double, 3>& lambda) {
  const double lo0 = lo[0], lo1 = lo[1], lo2 = lo[2], l0 = lambda[0], l1 = lambda[1], l2 = lambda[2];
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    x[3 * i] = lo0 + (x[3 * i] - lo0) * l0;
    x[3 * i + 1] = lo1 + (x[3 * i + 1] - lo1) * l1;
    x[3 * i + 2] = lo2 + (x[3 * i + 2] - lo2) * l2;
  }
}

// What the tangential springs need from the run (frictional scenes).
struct FrictionInputs {
  double mu_pair = 0.0;
  std::array<double, 3> mu_wall{};  // by the wall's axis: the die (x, y), the punches (z)
  double g_star = 0.0;              // Mindlin's G* of the material against itself [Pa]
  double dt = 0.0;                  // the step the positions last moved by
  std::array<double, 3> remap{};    // 1/lambda - 1 of each axis's last affine remap (periodic)
};

// What the sums get from a contact's tangential spring: F_t on i (-F_t on j), n x F_t (each
// torque is its lever times it), the stiffness each body sees, the work and friction work.
struct TangentialPiece {
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), nxf = Eigen::Vector3d::Zero();
  double stiffness = 0.0, work = 0.0, dissipated = 0.0;
};

// A wall contact's spring (a rigid wall, the mirror rule): the sphere alone is compliant, so
// the wall contact is the mirror pair sliding by 2 du (G* twice the pair's), its work half the
// pair's; the lever is the centre's distance D to the wall. Pairs run in lanes
// (tangential_lanes); a wall contact is one of a few, taken as it comes.
template <class Law>
TangentialPiece wall_tangential_piece(const Particles& p, const Contact& c, laws::Vec3<double>& xi,
                                      const Eigen::Vector3d& n, double D,
                                      const laws::ContactGeometry<double>& g,
                                      const typename Law::template State<double>& state, double f_n,
                                      const typename Law::template Params<double>& params,
                                      const FrictionInputs& fr, int axis) {
  TangentialPiece t;
  const double mu = fr.mu_wall[axis];
  if (!(mu > 0.0 && f_n > 0.0)) {  // nothing to slide against: the spring is dropped
    xi = {};
    return t;
  }
  const auto& si = p.vw[c.i];
  const Eigen::Vector3d v(si[0], si[1], si[2]), w(si[3], si[4], si[5]);
  const Eigen::Vector3d du = 2.0 * (v + w.cross(D * n)) * fr.dt;
  laws::TangentialState<double> s{xi, 0.0};
  const double a = Law::contact_radius(g, params, state);
  const auto o = laws::tangential<double>({n[0], n[1], n[2]}, {du[0], du[1], du[2]}, f_n, a,
                                          {mu, fr.g_star}, s);
  xi = s.xi;
  t.f = {o.force[0], o.force[1], o.force[2]};
  t.nxf = n.cross(t.f);
  t.stiffness = kTangentialModeFactor * o.stiffness * 2.0;
  t.work = 0.5 * o.work;
  t.dissipated = 0.5 * o.dissipated;
  return t;
}

// The frictional force pass takes the contacts in chunks of kLaneChunk: the normal part of each
// (scalar, as the frictionless pass), then the tangential springs of the chunk's pairs across
// contacts in SIMD lanes (tangential_lanes.hpp), then every sum in the list's order. One long
// loop left a contact's dependency chain (root, division, law, normal, spring rotation, root,
// division, torques) too long for the processor to overlap the next contact's; the lanes have
// no chain across contacts, and the sums, added in the same order as before, give the same bits.

// One chunk's contacts that add to a sum (they touch, or their normal work is not 0), in order.
struct ChunkRow {
  Eigen::Vector3d n;
  double force = 0.0, k = 0.0, branch_len = 0.0, work = 0.0, lever_i = 0.0, lever_j = 0.0;
  int i = 0, j = 0, axis = -1;
  int lane = -1;  // >= 0: its spring's results in the lanes; kWallPiece: in the row's wall piece
  bool touching = false, has_work = false;
  TangentialPiece wall;
};
constexpr int kWallPiece = -2;

struct FrictionScratch {
  TangentialLanes lanes;
  std::array<ChunkRow, kLaneChunk> rows;
};

// A contact's normal part: geometry, the law, the work of its normal force. Returns false for
// a contact that carries no force this step (with friction, its spring is dropped); otherwise
// `out` holds what the sums and the spring need. add_work(w) is called at most once, with the
// contact's normal work, where it has one.
template <class Law>
struct NormalPart {
  Eigen::Vector3d n;  // unit normal, from i towards j (or the wall)
  laws::ContactGeometry<double> g;
  typename Law::template State<double> state{};
  double force = 0.0, k = 0.0, branch_len = 0.0;
  int axis = -1;
};
template <class Law, bool Friction, class AddWork>
[[gnu::always_inline]] inline bool normal_part(Particles& p, const Box& box, const Eigen::Vector3d& L_box,
                                               Contact& c, std::size_t ci,
                                               const std::vector<double>& rho_local,
                                               const typename Law::template Params<double>& params,
                                               double viscous, double dt, long step,
                                               const std::vector<char>* hidden, std::vector<Spring>* springs,
                                               std::vector<laws::StateSlot>* states, long& capped,
                                               AddWork&& add_work, NormalPart<Law>& out) {
  using State = typename Law::template State<double>;
  constexpr bool kStateful = laws::has_state<Law>;
  const int i = c.i;
  Eigen::Vector3d& n = out.n;
  double& branch_len = out.branch_len;
  double rho = 0.0;
  laws::ContactGeometry<double>& g = out.g;
  int& axis = out.axis;
  Eigen::Vector3d d;
  if (c.j >= 0) {
    d = branch_vector(p, L_box, c);
    const double d2 = d.squaredNorm(), reach = p.r[i] + p.r[c.j];
    // A pair certainly apart (by more than the root's rounding) of a law whose force vanishes
    // there, radii fixed: no root. Its work adds 0 unless it just opened; the squared distance
    // is kept for the trapezoid of the step it closes (last_overlap).
    if constexpr (laws::free_when_open<Law>()) {
      if (!hidden && d2 > reach * reach * (1.0 + 1e-12)) {
        auto& h = c.history;
        if (h.last == ContactHistory::Last::overlap && h.last_force != 0.0)
          add_work(0.5 * (0.0 + h.last_force) * ((reach - std::sqrt(d2)) - h.last_delta));
        h.last = ContactHistory::Last::distance_sq;
        h.last_delta = d2;
        h.last_force = 0.0;
        if constexpr (Friction) (*springs)[ci] = {};  // an open contact loses its spring
        return false;
      }
    }
    branch_len = std::sqrt(d2);  // d.norm(), bit for bit
    g.delta = reach - branch_len;  // laws::pair_geometry's, as it computes it
  } else {  // wall: mirror rule
    const WallSide ws = wall_side(p, box, c);
    axis = ws.axis;
    n = ws.n;
    g = laws::wall_geometry(p.r[i], ws.gap);
    if constexpr (Law::reads_rho) rho = rho_local[i];
    branch_len = ws.gap;
  }
  // Apart, and not taken above (a wall, volume-conserving radii, a pair within rounding of
  // touching): a law whose force vanishes there (free_when_open) is not called, nor is the
  // normal or r* computed (two divisions); the bookkeeping is the general path's for a
  // force of 0.
  if constexpr (laws::free_when_open<Law>()) {
    if (!(g.delta > 0.0)) {
      if (c.history.last != ContactHistory::Last::none)
        add_work((c.j >= 0 ? 0.5 : 0.25) * (0.0 + c.history.last_force) * (g.delta - last_overlap(p, c)));
      c.history.last = ContactHistory::Last::overlap;
      c.history.last_delta = g.delta;
      c.history.last_force = 0.0;
      if constexpr (Friction) (*springs)[ci] = {};  // an open contact loses its spring
      return false;
    }
  }
  if (c.j >= 0) {
    g = laws::pair_geometry(p.r[i], p.r[c.j], branch_len);
    n = d / branch_len;
    if constexpr (Law::reads_rho) rho = 0.5 * (rho_local[i] + rho_local[c.j]);
  }
  // A contact hidden behind another of its particle's (volume-conserving radii only) touches
  // nothing: the geometry of the cut particle says so.
  if (hidden && (*hidden)[ci]) g.delta = std::min(g.delta, 0.0);
  const double delta = g.delta;
  State& state = out.state;
  if constexpr (kStateful) state = laws::load_state<State>((*states)[ci]);
  const auto o = Law::evaluate(g, rho, params, state);
  if constexpr (kStateful) laws::store_state((*states)[ci], state);
  double force = o.force;
  const double k = o.critical_stiffness;
  capped += o.rho_capped;
  // Work done on the contact (stored elastically or dissipated plastically), trapezoid in
  // delta; a wall contact is half of its mirror pair (delta = 2 delta_w).
  if (c.history.last != ContactHistory::Last::none)
    add_work((c.j >= 0 ? 0.5 : 0.25) * (force + c.history.last_force) * (delta - last_overlap(p, c)));
  c.history.last = ContactHistory::Last::overlap;
  c.history.last_delta = delta;
  c.history.last_force = force;
  if (force <= 0.0 && delta <= 0.0) {
    if constexpr (Friction) (*springs)[ci] = {};  // an open contact loses its spring
    return false;
  }
  // Overlaps beyond 1.5 R (centres nearly crossing) only come from an unstable step. A
  // volume-conserving particle (hidden != null) is cut deeper, its free radius growing where it
  // is free: near rho 0.98 in a die a wall plane comes to 0.25 R of the centre (delta = 1.5 R)
  // smoothly, the radii and the kinetic energy steady (bench/logs/vc-dem-2026-12-16.txt);
  // there the limit is the centre at 0.05 R of the plane.
  const double limit = hidden ? 1.9 : 1.5;
  const double r_small = std::min(p.r[i], c.j >= 0 ? p.r[c.j] : p.r[i]);  // R of delta/R below
  if (delta > limit * r_small || !std::isfinite(force))
    throw SimulationError(fmt::format(
        "step {}: contact {}-{}{} has overlap delta/R = {:.3f} (R the smaller radius) and force {:.3g} N (stiffness {:.3g} "
        "N/m, dt {:.3g} s): the run is unstable; lower dt_safety or the strain per step",
        step, p.original[i], c.j >= 0 ? std::to_string(p.original[c.j]) : "wall" + std::to_string(-c.j - 1),
        // which periodic image of the partner, when it is not the particle itself
        c.shift == std::array<int, 3>{0, 0, 0}
            ? std::string()
            : fmt::format(" (image {},{},{})", c.shift[0], c.shift[1], c.shift[2]),
        delta / r_small, force, k, dt));
  if (viscous > 0 && c.j >= 0 && delta > 0) {  // viscous normal damping, fraction of critical
    const double m_eff = p.m[i] * p.m[c.j] / (p.m[i] + p.m[c.j]);
    const double vn = (p.v[c.j] - p.v[i]).dot(n);
    force = std::max(0.0, force - 2.0 * viscous * std::sqrt(m_eff * k) * vn);
  }
  out.force = force;
  out.k = k;
  return true;
}

// A range's scalar sums, in locals, not through `ForceSums` (whose stores the compiler cannot
// keep in registers next to the force array's), added to it at the range's end.
struct RangeSums {
  std::array<double, 6> wall_force{};
  std::array<double, 3> love_weber{};
  double contact_work = 0.0;
  int pair_contacts = 0;
  long capped = 0;

  // A touching contact's normal force F along n: -F n on i and F n on j (add_force(particle,
  // vector) adds to its row), or F on the wall; its stiffness k on both; its share of the
  // Love-Weber sum at branch length D.
  template <class AddForce>
  [[gnu::always_inline]] void add_normal(int i, int j, int axis, const Eigen::Vector3d& n, double force, double k,
                                         double D, double* ko, AddForce&& add_force) {
    add_force(i, -force * n);
    ko[i] += k;
    if (j >= 0) {
      add_force(j, force * n);
      ko[j] += k;
      for (int a = 0; a < 3; ++a) love_weber[a] += force * n[a] * n[a] * D;
      if (force > 0) ++pair_contacts;
    } else {
      wall_force[-j - 1] += force;
      love_weber[axis] += force * D;
    }
  }
  void add_into(ForceSums& acc) const {
    for (int w = 0; w < 6; ++w) acc.wall_force[w] += wall_force[w];
    for (int a = 0; a < 3; ++a) acc.love_weber[a] += love_weber[a];
    acc.contact_work += contact_work;
    acc.pair_contacts += pair_contacts;
    acc.capped += capped;
  }
};

// The frictionless pass over contacts [begin, end): each contact's normal part, added as it
// comes.
template <class Law>
void frictionless_range(Particles& p, const Box& box, std::vector<Contact>& contacts,
                        const std::vector<double>& rho_local, const typename Law::template Params<double>& params,
                        double viscous, double dt, long step, std::size_t begin, std::size_t end,
                        ForceSums& acc, const std::vector<char>* hidden, std::vector<laws::StateSlot>* states) {
  const Eigen::Vector3d L_box = box.size();
  Eigen::Vector3d* const fo = acc.f.data();
  double* const ko = acc.stiffness.data();
  RangeSums sums;
  for (std::size_t ci = begin; ci < end; ++ci) {
    auto& c = contacts[ci];
    NormalPart<Law> np;
    if (!normal_part<Law, false>(p, box, L_box, c, ci, rho_local, params, viscous, dt, step, hidden, nullptr,
                                 states, sums.capped, [&](double w) { sums.contact_work += w; }, np))
      continue;
    sums.add_normal(c.i, c.j, np.axis, np.n, np.force, np.k, np.branch_len, ko,
                    [&](int q, const Eigen::Vector3d& v) { fo[q] += v; });
  }
  sums.add_into(acc);
}

// The frictional pass over contacts [begin, end), in chunks (kLaneChunk): normal parts, the
// pairs' springs in lanes, then the sums in the list's order (each contact's normal force and
// stiffness, then its spring's force, torques and stiffness, as one contact at a time did).
template <class Law>
void frictional_range(Particles& p, const Box& box, std::vector<Contact>& contacts,
                      const std::vector<double>& rho_local, const typename Law::template Params<double>& params,
                      double viscous, double dt, long step, std::size_t begin, std::size_t end,
                      ForceSums& acc, const std::vector<char>* hidden, const FrictionInputs& fr,
                      std::vector<Spring>& springs, std::vector<laws::StateSlot>* states) {
  const Eigen::Vector3d L_box = box.size();
  if (!acc.scratch) acc.scratch = std::make_unique<FrictionScratch>();
  TangentialLanes& lanes = acc.scratch->lanes;
  auto& rows = acc.scratch->rows;
  ForceTorque* const ft = acc.ft.data();
  double* const ko = acc.stiffness.data();
  RangeSums sums;
  double friction_work = 0.0;
  std::array<std::array<double, 3>, 6> wall_shear{};
  for (std::size_t chunk = begin; chunk < end; chunk += kLaneChunk) {
    const std::size_t chunk_end = std::min(end, chunk + kLaneChunk);
    int row_count = 0, lane_count = 0;
    // 1. Normal parts; the springs' inputs into the lanes (pairs) or taken now (walls).
    for (std::size_t ci = chunk; ci < chunk_end; ++ci) {
      auto& c = contacts[ci];
      ChunkRow& r = rows[row_count];
      r.has_work = false;
      NormalPart<Law> np;
      const bool touching = normal_part<Law, true>(
          p, box, L_box, c, ci, rho_local, params, viscous, dt, step, hidden, &springs, states, sums.capped,
          [&](double w) {
            r.work = w;
            r.has_work = true;
          },
          np);
      if (!touching) {
        if (r.has_work && r.work != 0.0) {  // a 0 adds nothing to the sum
          r.touching = false;
          ++row_count;
        }
        continue;
      }
      r.touching = true;
      r.i = c.i;
      r.j = c.j;
      r.axis = np.axis;
      r.n = np.n;
      r.force = np.force;
      r.k = np.k;
      r.branch_len = np.branch_len;
      r.lane = -1;
      ++row_count;
      if (c.j < 0) {
        r.wall = wall_tangential_piece<Law>(p, c, springs[ci], np.n, np.branch_len, np.g, np.state, np.force,
                                            params, fr, np.axis);
        if (r.wall.stiffness != 0.0) r.lane = kWallPiece;
        r.lever_i = np.branch_len;
        continue;
      }
      const double a = Law::contact_radius(np.g, params, np.state);
      if (!(fr.mu_pair > 0.0 && np.force > 0.0) || !(laws::tangential_stiffness(fr.g_star, a) > 0.0)) {
        springs[ci] = {};  // nothing to slide against, or no area: the spring is dropped
        continue;
      }
      // To the middle of the overlap (as LAMMPS `granular`; the radical plane for equal radii).
      r.lever_i = p.r[c.i] - 0.5 * np.g.delta;
      r.lever_j = np.branch_len - r.lever_i;
      const int l = r.lane = lane_count++;
      const auto &si = p.vw[c.i], &sj = p.vw[c.j];  // (v, w) of each
      for (int q = 0; q < 3; ++q) {
        lanes.n[q][l] = np.n[q];
        lanes.dv[q][l] = si[q] - sj[q];
        lanes.wl[q][l] = r.lever_i * si[3 + q] + r.lever_j * sj[3 + q];
        lanes.xi[q][l] = springs[ci][q];
      }
      lanes.D[l] = np.branch_len;
      lanes.f_n[l] = np.force;
      lanes.a[l] = a;
      lanes.contact[l] = ci;
    }
    // 2. The pairs' springs.
    tangential_lanes(lanes, lane_count, {fr.mu_pair, fr.g_star, fr.dt, fr.remap});
    for (int l = 0; l < lane_count; ++l) springs[lanes.contact[l]] = {lanes.xi[0][l], lanes.xi[1][l], lanes.xi[2][l]};
    // 3. The sums, contact by contact.
    for (int k_row = 0; k_row < row_count; ++k_row) {
      const ChunkRow& r = rows[k_row];
      if (r.has_work) sums.contact_work += r.work;
      if (!r.touching) continue;
      const int i = r.i;
      const Eigen::Vector3d& n = r.n;
      sums.add_normal(i, r.j, r.axis, n, r.force, r.k, r.branch_len, ko,
                      [&](int q, const Eigen::Vector3d& v) { add3(ft[q], 0, v); });
      if (r.lane == -1) continue;
      TangentialPiece t;
      if (r.lane == kWallPiece) {
        t = r.wall;
      } else {
        const int l = r.lane;
        t.f = {lanes.f[0][l], lanes.f[1][l], lanes.f[2][l]};
        t.nxf = {lanes.nxf[0][l], lanes.nxf[1][l], lanes.nxf[2][l]};
        t.stiffness = lanes.stiffness[l];
        t.work = lanes.work[l];
        t.dissipated = lanes.dissipated[l];
      }
      add3(ft[i], 0, t.f);
      add3(ft[i], 3, r.lever_i * t.nxf);
      ko[i] += t.stiffness;
      sums.contact_work += t.work;
      friction_work += t.dissipated;
      if (r.j >= 0) {
        add3(ft[r.j], 0, -t.f);
        add3(ft[r.j], 3, r.lever_j * t.nxf);
        ko[r.j] += t.stiffness;
        // -F_t is the force on j, d = D n the branch vector: trace-free, the pressure keeps.
        for (int a = 0; a < 3; ++a) sums.love_weber[a] -= t.f[a] * n[a] * r.branch_len;
      } else {
        for (int a = 0; a < 3; ++a) wall_shear[-r.j - 1][a] -= t.f[a];
      }
    }
  }
  sums.add_into(acc);
  for (int w = 0; w < 6; ++w)
    for (int a = 0; a < 3; ++a) acc.wall_shear[w][a] += wall_shear[w][a];
  acc.friction_work += friction_work;
}

// Every input that changes a result, as name = value lines: the checkpoint's key.
io::CheckpointKey input_key(const Packing& p, const Material& m, const LawOptions& law,
                            const CompactionOptions& o) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a of the packing's numbers
  auto mix = [&](const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ULL;
  };
  for (const auto& c : p.centres) mix(c.data(), 3 * sizeof(double));
  mix(p.radii.data(), p.radii.size() * sizeof(double));
  mix(p.lo.data(), 3 * sizeof(double));
  mix(p.hi.data(), 3 * sizeof(double));
  auto num = [](double v) { return laws::number(v, 17); };
  io::CheckpointKey k{
      {"packing.spheres", std::to_string(p.centres.size())},
      {"packing.hash", fmt::format("{:016x}", h)},
      {"packing.periodic", fmt::format("{}{}{}", p.periodic[0], p.periodic[1], p.periodic[2])},
      {"material.sigma0", num(m.sigma0)},
      {"material.m", num(m.m)},
      {"material.E", num(m.young)},
      {"material.nu", num(m.poisson)},
      {"material.density", num(m.density)}};
  for (const auto& [name, value] : law.key(m)) k.emplace_back("law." + name, value);
  for (const auto& [name, value] : o.describe()) k.emplace_back("option." + name, value);
  return k;
}

// One compaction with law L, with or without friction: the stages of a step, in order, as
// member functions.
template <class Law, bool Friction>
class Compaction {
 public:
  using Params = typename Law::template Params<double>;

  Compaction(const Packing& packing, const Material& mat, const LawOptions& law,
             const Params& params, const CompactionOptions& opt, const RunHooks& hooks)
      : packing_(packing), mat_(mat), law_(law), params_(params), opt_(opt), hooks_(hooks) {
    setup_particles();
    box_ = {packing.lo, packing.hi, packing.periodic, packing.periodic[0]};
    nb_.skin = opt.skin * p_.r_min;
    nb_.track_springs = Friction;
    nb_.track_states = laws::has_state<Law>;
    DensityPolicy policy{opt.voronoi_displacement, opt.voronoi_volume, opt.voronoi_predict,
                         opt.voronoi_every, opt.voronoi_skip_below_rho0, Law::rho_threshold(params),
                         opt.voronoi_backend, Law::reads_rho};
    density_ = LocalDensity(policy, p_, box_, packing.density(), opt.threads);
    // Ceiling of the step before contacts stiffen: the critical stiffness of a contact at 1 %
    // of the smallest radius.
    typename Law::template State<double> fresh{};
    const laws::ContactGeometry<double> g_ref{0.01 * p_.r_min, 0.5 * p_.r_min};
    double k_ref = Law::evaluate(g_ref, 0.5, params, fresh).critical_stiffness;
    if constexpr (Friction) {
      fr_.mu_pair = opt.friction;
      fr_.mu_wall = {opt.wall_friction, opt.wall_friction, opt.punch_friction};
      fr_.g_star = laws::effective_shear_modulus(mat.young, mat.poisson, mat.young, mat.poisson);
      k_ref += kTangentialModeFactor *
               laws::tangential_stiffness(fr_.g_star, Law::contact_radius(g_ref, params, fresh));
    }
    dt_ceiling_ = opt.dt_safety * std::sqrt(*std::min_element(p_.m.begin(), p_.m.end()) / k_ref);
    solid_ = packing.solid_volume();
    loaded_ = loaded_axes(opt.loading);
    // The inputs do not change during a run: the key (a hash over the packing) once.
    if (!opt.checkpoint.empty()) key_ = input_key(packing, mat, law, opt);
  }

  CompactionResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    last_progress_ = t0;
    nb_.build(p_, box_, clock_.strain, opt_.threads, density_.tessellated_positions());
    clock_.dt = opt_.fixed_dt > 0 ? opt_.fixed_dt : dt_ceiling_;
    clock_.next_output = packing_.density();
    if (opt_.resume && std::filesystem::exists(opt_.checkpoint)) {
      resume();
    } else {
      measure(packing_.density());
    }
    auto last_checkpoint = std::chrono::steady_clock::now();
    StageSeconds& s = res_.stages;
    while (true) {
      auto tick = std::chrono::steady_clock::now();
      // Adds the time since the last tick to a stage's total.
      auto charge = [&tick](double& total) {
        const auto now = std::chrono::steady_clock::now();
        total += std::chrono::duration<double>(now - tick).count();
        tick = now;
      };
      if (stopped_at_point()) break;
      if (!opt_.checkpoint.empty() && seconds_since(last_checkpoint) > opt_.checkpoint_seconds) {
        save_checkpoint();
        last_checkpoint = std::chrono::steady_clock::now();
      }
      const bool stop = stop_reached() || stopped_at_point();  // the last point measured there
      charge(s.output);
      if (stop) break;
      neighbours();
      charge(s.neighbours);
      free_radii();
      charge(s.radii);
      local_density();
      charge(s.local_density);
      // With the strain known before the step, each thread integrates its particles in the
      // force pass's region as soon as their rows are complete (the forces stage's time then
      // holds the integration's); under the servo the strain reads this step's stresses, and
      // the integration waits for the whole force pass.
      const bool together = !strain_reads_forces();
      if (together) plan_boundary();
      forces(together);
      charge(s.forces);
      if (!together) plan_boundary();
      move_boundary();
      charge(s.boundary);
      if (!together) integrate();
      finish_integration();
      advance_clock();
      charge(s.integration);
      const bool go_on = observe();
      if (go_on) {
        measure_if_due();
        progress(t0);
      }
      charge(s.output);
      if (!go_on) break;
    }
    if (!opt_.checkpoint.empty()) save_checkpoint();  // a stopped run continues from here
    return finish(t0);
  }

 private:
  static double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }
  double density() const { return solid_ / box_.volume(); }
  double mean_stress() const {
    return (t_.love_weber[0] + t_.love_weber[1] + t_.love_weber[2]) / (3.0 * box_.volume());
  }

  // Particles in spatial order (neighbours close in memory), masses, initial velocities.
  void setup_particles() {
    if (opt_.sort_particles) {
      p_.original = spatial_order(packing_);
    } else {
      p_.original.resize(packing_.centres.size());
      std::iota(p_.original.begin(), p_.original.end(), 0);
    }
    for (int k : p_.original) {
      p_.x.push_back(packing_.centres[k]);
      p_.r.push_back(packing_.radii[k]);
    }
    p_.r0 = p_.r;
    const int n = p_.size();
    p_.v.assign(n, Eigen::Vector3d::Zero());
    if (!hooks_.initial_velocity.empty()) {
      if (hooks_.initial_velocity.size() != p_.x.size())
        throw InputError("compaction: initial velocities do not match the particles");
      for (int i = 0; i < n; ++i) p_.v[i] = hooks_.initial_velocity[p_.original[i]];
    }
    p_.r_min = *std::min_element(p_.r.begin(), p_.r.end());
    p_.r_max = *std::max_element(p_.r.begin(), p_.r.end());
    for (double r : p_.r)
      p_.m.push_back(opt_.mass_scale * mat_.density * 4.0 / 3.0 * std::numbers::pi * r * r * r);
    uniform_mass_ = std::all_of(p_.m.begin(), p_.m.end(), [&](double m) { return m == p_.m[0]; });
    if constexpr (Friction) {
      p_.w.assign(n, Eigen::Vector3d::Zero());
      for (int i = 0; i < n; ++i) {
        p_.inertia.push_back(0.4 * p_.m[i] * p_.r[i] * p_.r[i]);
        p_.inv_inertia.push_back(1.0 / p_.inertia.back());
      }
      if (!hooks_.initial_angular_velocity.empty()) {
        if (hooks_.initial_angular_velocity.size() != p_.x.size())
          throw InputError("compaction: initial angular velocities do not match the particles");
        for (int i = 0; i < n; ++i) p_.w[i] = hooks_.initial_angular_velocity[p_.original[i]];
      }
      sync_vw();
    } else if (!hooks_.initial_angular_velocity.empty()) {
      throw InputError("compaction: initial angular velocities need friction (a frictionless "
                       "scene does not rotate its particles)");
    }
  }

  // The target density or stress, or the step budget; the last measurement. In a press cycle
  // the target ends the compression only, and the cycle's last phase ends the run.
  bool stop_reached() {
    const double d = density();
    if (clock_.phase == Phase::compress && compression_target(d)) {
      if (opt_.cycle) {
        measure(d);
        begin_phase(opt_.hold_steps > 0 ? Phase::hold : Phase::unload);
        return false;
      }
      res_.reached_target = true;
    } else if (clock_.phase != Phase::compress && cycle_phase()) {
      res_.reached_target = true;
    } else if (clock_.step >= opt_.max_steps) {
      res_.stop_reason = fmt::format("max_steps = {} reached at density {:.4f} ({})", opt_.max_steps, d,
                                     kPhaseNames[int(clock_.phase)]);
    } else {
      return false;
    }
    measure(d);
    return true;
  }
  bool compression_target(double d) {
    if (d >= opt_.rho_max) return true;
    if (opt_.stress_max > 0 && mean_stress() >= opt_.stress_max) {
      res_.stop_reason = fmt::format("mean stress reached {:.4g} Pa at density {:.4f}", opt_.stress_max, d);
      return true;
    }
    if (opt_.punch_stress_max > 0 && wall_stress(5) >= opt_.punch_stress_max) {
      res_.stop_reason = fmt::format("top punch stress reached {:.4g} Pa at density {:.4f}",
                                     opt_.punch_stress_max, d);
      return true;
    }
    return false;
  }

  // 0b. The press cycle after the compression: hold, unload the punch until the larger punch
  // force is below release_fraction of its value when the unloading began, then release the
  // compact (die walls and punch drawn back) until every wall force is below that fraction of
  // the largest at the release's start. Each phase's end is a curve point; true when done.
  bool cycle_phase() {
    const auto& F = t_.wall_force;
    const double frac = opt_.release_fraction;
    switch (clock_.phase) {
      case Phase::hold:
        if (clock_.step - clock_.phase_start < opt_.hold_steps) return false;
        measure(density());
        begin_phase(Phase::unload);
        return false;
      case Phase::unload:
        if (std::max(F[4], F[5]) > frac * clock_.phase_peak) return false;
        measure(density());
        begin_phase(Phase::release);
        return false;
      case Phase::release:
        if (*std::max_element(F.begin(), F.end()) > frac * clock_.phase_peak) return false;
        finish_cycle();
        return true;
      default:
        return true;
    }
  }
  void begin_phase(Phase next) {
    auto& c = res_.cycle;
    const auto& F = t_.wall_force;
    if (clock_.phase == Phase::compress) {
      c.peak_density = density();
      c.peak_punch_stress = wall_stress(5);
      c.peak_bottom_ratio = c.peak_punch_stress > 0 ? wall_stress(4) / c.peak_punch_stress : 0.0;
      c.peak_die_stress = die_stress();
      box_at_peak_ = box_.size();
    } else if (clock_.phase == Phase::unload) {
      c.unloaded_density = density();
      c.residual_die_stress = die_stress();
    }
    clock_.phase = next;
    clock_.phase_start = clock_.step;
    clock_.phase_peak = next == Phase::release ? *std::max_element(F.begin(), F.end())
                                               : std::max(F[4], F[5]);
  }
  // The free compact. A wall drawn back until its force vanishes stands at the compact's
  // surface (no overlap under the mirror rule), so the walls measure the spring-back against
  // the die and the punch gap at the peak. Its density is the peak's over that growth.
  void finish_cycle() {
    auto& c = res_.cycle;
    const Eigen::Vector3d box = box_.size();
    const Eigen::Vector3d growth{box[0] / box_at_peak_[0], box[1] / box_at_peak_[1], box[2] / box_at_peak_[2]};
    c.springback_axial = growth[2] - 1.0;
    c.springback_radial = 0.5 * (growth[0] + growth[1]) - 1.0;
    c.final_density = c.peak_density / growth.prod();
    const double volume = solid_ / c.final_density;
    for (int a = 0; a < 3; ++a) c.residual_stress[a] = t_.love_weber[a] / volume;
    c.done = true;
    clock_.phase = Phase::done;
  }
  // Wall w's area (the box's volume over its edge along the wall's axis) and normal stress.
  double wall_area(int w) const {
    const Eigen::Vector3d L = box_.size();
    return L.prod() / L[w / 2];
  }
  double wall_stress(int w) const { return t_.wall_force[w] / wall_area(w); }
  double die_stress() const { return 0.25 * (wall_stress(0) + wall_stress(1) + wall_stress(2) + wall_stress(3)); }

  // 1. Neighbours: rebuilt on displacement (neighbours.hpp).
  void neighbours() {
    // The largest move since the build comes from the last integration; before the first
    // step (and after a resume) a pass of its own.
    const double moved_sq = moved_sq_ >= 0 ? moved_sq_ : nb_.largest_move_sq(p_, opt_.threads);
    moved_sq_ = -1.0;
    if (nb_.needs_rebuild(moved_sq, box_, clock_.strain))
      nb_.build(p_, box_, clock_.strain, opt_.threads, density_.tessellated_positions());
  }

  // 1b. Volume-conserving particles (dem/common/truncated_sphere.hpp): each free radius from
  // its contact planes at the last step's radii (the radical plane of a pair, the wall itself),
  // so that the sphere cut by them keeps its volume. The stiffness the time step sees is raised
  // by the radius's response: moving a contact plane by e grows the radius by
  // beta A_k e / A_free, which every other contact of the particle feels at once.
  void free_radii() {
    if (!law_.volume_conserving) return;
    const int n = p_.size();
    planes_.resize(n);
    for (auto& v : planes_) v.clear();
    slopes_.resize(n);
    for (auto& v : slopes_) v.clear();
    const Eigen::Vector3d L = box_.size();
    owner_.resize(n);
    for (auto& v : owner_) v.clear();
    for (std::size_t ci = 0; ci < nb_.contacts.size(); ++ci) {
      const auto& c = nb_.contacts[ci];
      const int i = c.i;
      if (c.j >= 0) {
        const Eigen::Vector3d d = branch_vector(p_, L, c);
        const double D = d.norm(), ri = p_.r[i], rj = p_.r[c.j];
        if (!(D < ri + rj)) continue;
        const double di = (D * D + ri * ri - rj * rj) / (2.0 * D);  // radical plane
        planes_[i].push_back({d / D, di});
        owner_[i].push_back(ci);
        planes_[c.j].push_back({-d / D, D - di});
        owner_[c.j].push_back(ci);
        // How each plane moves with its own particle's radius (not at all against the
        // particle's own periodic image: both ends grow alike).
        slopes_[i].push_back(c.j == i ? 0.0 : ri / D);
        slopes_[c.j].push_back(c.j == i ? 0.0 : rj / D);
      } else {
        const WallSide ws = wall_side(p_, box_, c);
        if (!(ws.gap < p_.r[i])) continue;
        planes_[i].push_back({ws.n, ws.gap});
        owner_[i].push_back(ci);
        slopes_[i].push_back(0.0);
      }
    }
    // Hidden contacts (the disk wholly beyond another plane) drop out of the particle and of
    // the forces; their caps lie inside the others', so the volume does not change.
    hidden_.assign(nb_.contacts.size(), 0);
    for (int i = 0; i < n; ++i) {
      auto& pl = planes_[i];
      for (std::size_t k = 0; k < pl.size(); ++k)
        if (common::hidden_plane(p_.r[i], pl, k)) hidden_[owner_[i][k]] = 1;
    }
    for (int i = 0; i < n; ++i) {
      std::size_t keep = 0;
      for (std::size_t k = 0; k < planes_[i].size(); ++k)
        if (!hidden_[owner_[i][k]]) {
          slopes_[i][keep] = slopes_[i][k];
          planes_[i][keep++] = planes_[i][k];
        }
      planes_[i].resize(keep);
      slopes_[i].resize(keep);
    }
    // One Newton step a step from the last radius, the particle's own radius implicit in its
    // planes (common::free_radius_step). Solving each radius to convergence at its neighbours'
    // last radii instead is a Jacobi iteration of the coupled radii, one sweep a step, whose
    // alternating mode (one particle up, its neighbour down) has the factor ~ -gain: past
    // gain ~ 1.5 (rho ~ 0.82 in a random die packing) the radii oscillated from step to step
    // with a growing amplitude until an overlap passed 1.5 R (bench/logs/vc-dem-2026-12-16.txt).
    gain_.resize(n);
    grown_.resize(n);
    const double beta = law_.surface_fraction;
    std::vector<std::string> errors(chunk_count(opt_.threads, n));
    for_chunks(opt_.threads, n, [&](int t, std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        try {
          const common::RadiusStep s = common::free_radius_step(p_.r0[i], planes_[i], slopes_[i], p_.r[i], beta);
          grown_[i] = s.radius;
          gain_[i] = s.gain;
        } catch (const SimulationError& ex) {
          errors[t] = fmt::format("step {}: particle {}: {}", clock_.step, p_.original[i], ex.what());
          grown_[i] = p_.r[i];
          gain_[i] = 0.0;
        }
      }
    });
    for (const auto& e : errors)
      if (!e.empty()) throw SimulationError(e);
    double growth = 0.0;
    for (int i = 0; i < n; ++i) {
      p_.r[i] = grown_[i];
      growth = std::max(growth, grown_[i] - nb_.r_build[i]);
    }
    p_.r_max = *std::max_element(p_.r.begin(), p_.r.end());
    nb_.radius_growth = growth;
  }

  // 2. Local solid fraction, for a law that reads it, once contacts exist (local_density.hpp).
  void local_density() {
    if constexpr (Law::reads_rho)
      if (clock_.have_contact) density_.update(clock_.step, p_, box_);
  }

  // 3. Contact forces: contacts split into contiguous ranges, one per thread, each summing into
  // its own buffer; the buffers are added in thread order, so a run is deterministic for a
  // given thread count. With `and_motion`, each thread then integrates its particles
  // (integrate_rows): those whose rows no earlier thread touched at once, the others once the
  // earlier threads have summed their faces (the contacts that touch later threads' rows,
  // which each thread sums first), so that no thread waits for a whole pass.
  void forces(bool and_motion) {
    const std::size_t n = p_.x.size(), nc = nb_.contacts.size();
    const int t_count = std::max(1, std::min<int>(opt_.threads, static_cast<int>(nc / 256) + 1));
    sums_.resize(t_count);
    std::vector<std::string> errors(t_count);
    // The first particle of each range: its rows and those after are all the range touches.
    std::vector<std::size_t> first(t_count, 0);
    for (int t = 1; t < t_count; ++t) first[t] = static_cast<std::size_t>(nb_.contacts[nc * t / t_count].i);
    // The blocks each thread touches beyond its rows: the same until the list or the split
    // changes.
    const bool new_split = nb_.builds != beyond_build_ || first != row_first_;
    beyond_.resize(t_count);
    beyond_build_ = nb_.builds;
    row_first_ = std::move(first);
    ends_.assign(t_count, ChunkEnd{});
    ready_.resize(t_count);
    faced_.resize(t_count);
    faces_.resize(t_count);
    ++pass_;
    run_team(t_count, [&](int t) {
      const std::size_t b = nc * t / t_count, e = nc * (t + 1) / t_count;
      const std::size_t own_end = t + 1 < t_count ? row_first_[t + 1] : n;
      if (new_split) faces_[t] = mark_beyond(b, e, own_end, n, beyond_[t]);
      stamp(ready_[t]);  // the blocks beyond its rows it touches: flagged
      sums_[t].reset(n, Friction, row_first_[t], own_end, beyond_[t]);
      auto range = [&](std::size_t rb, std::size_t re) {
        const auto* hidden = law_.volume_conserving ? &hidden_ : nullptr;
        if constexpr (Friction) {
          frictional_range<Law>(p_, box_, nb_.contacts, density_.rho(), params_, opt_.viscous_damping, clock_.dt,
                                clock_.step, rb, re, sums_[t], hidden, fr_, nb_.springs, &nb_.states);
        } else {
          frictionless_range<Law>(p_, box_, nb_.contacts, density_.rho(), params_, opt_.viscous_damping,
                                  clock_.dt, clock_.step, rb, re, sums_[t], hidden, &nb_.states);
        }
      };
      // The contacts that touch later threads' rows first (its faces), so that those threads
      // complete their rows while this one sums the rest: the later thread, which gathers and
      // moves them at its end, no longer waits for the whole pass (bench/README.md).
      const auto [w, m] = faces_[t];
      try {
        range(b, w);
        range(m, e);
      } catch (const std::exception& ex) {
        errors[t] = ex.what();
      }
      stamp(faced_[t]);  // the rows beyond its own summed (also after an error: no thread waits for ever)
      try {
        if (errors[t].empty()) range(w, m);
      } catch (const std::exception& ex) {
        errors[t] = ex.what();
      }
      if (and_motion) integrate_rows(t, row_first_[t], own_end, true);
    });
    for (const auto& e : errors)
      if (!e.empty()) throw SimulationError(e);
    // The rows stay in the threads' buffers: the integration reads each where it was summed,
    // adding the few rows earlier threads also touched (gather_rows).
    ForceSums& total = sums_[0];
    for (int t = 1; t < t_count; ++t) {
      for (int w = 0; w < 6; ++w) total.wall_force[w] += sums_[t].wall_force[w];
      if constexpr (Friction) {
        for (int w = 0; w < 6; ++w)
          for (int a = 0; a < 3; ++a) total.wall_shear[w][a] += sums_[t].wall_shear[w][a];
        total.friction_work += sums_[t].friction_work;
      }
      for (int a = 0; a < 3; ++a) total.love_weber[a] += sums_[t].love_weber[a];
      total.contact_work += sums_[t].contact_work;
      total.pair_contacts += sums_[t].pair_contacts;
      total.capped += sums_[t].capped;
    }
    if constexpr (Friction) {
      t_.wall_shear = total.wall_shear;
      t_.friction_work += total.friction_work;
    }
    t_.wall_force = total.wall_force;
    t_.love_weber = total.love_weber;
    t_.contact_work += total.contact_work;
    t_.pair_contacts = total.pair_contacts;
    t_.capped = total.capped;
    count_capped();
  }

  // The blocks of rows at or after own_end that contacts [b, e) touch (none if own_end is n),
  // and the range's faces: [b, faces.first) holds every contact of its first half that
  // touches such a row, [faces.second, e) every one of its second half (in a periodic cell
  // the far face, which the first thread's first particles reach, and the near face).
  std::pair<std::size_t, std::size_t> mark_beyond(std::size_t b, std::size_t e, std::size_t own_end, std::size_t n,
                                                  std::vector<char>& flags) const {
    flags.assign(own_end < n ? (n + kRowBlock - 1) / kRowBlock : 0, 0);
    std::pair<std::size_t, std::size_t> faces{b, e};
    if (flags.empty()) return faces;
    const std::size_t mid = b + (e - b) / 2;
    std::size_t last_first = b, first_second = e;
    for (std::size_t ci = b; ci < e; ++ci) {
      // i too: a split within a particle's contacts leaves its first ones to this thread.
      const std::size_t i = static_cast<std::size_t>(nb_.contacts[ci].i);
      const int j = nb_.contacts[ci].j;
      const bool beyond_i = i >= own_end, beyond_j = j >= 0 && static_cast<std::size_t>(j) >= own_end;
      if (beyond_i) flags[i / kRowBlock] = 1;
      if (beyond_j) flags[static_cast<std::size_t>(j) / kRowBlock] = 1;
      if (beyond_i || beyond_j) {
        if (ci < mid) last_first = ci + 1;
        else first_second = std::min(first_second, ci);
      }
    }
    return {last_first, first_second};
  }
  bool touched_beyond(std::size_t t, std::size_t i) const {
    const std::vector<char>& flags = beyond_[t];
    return flags.empty() || flags[i / kRowBlock];
  }

  // Contacts that read rho at the law's cap: counted, and said once on stderr.
  void count_capped() {
    if (t_.capped == 0) return;
    ++res_.rho_cap_steps;
    res_.rho_cap_contacts_max = std::max(res_.rho_cap_contacts_max, t_.capped);
    if (res_.rho_cap_first_step >= 0) return;
    res_.rho_cap_first_step = clock_.step;
    if (opt_.progress_seconds > 0)
      std::fprintf(stderr,
                   "densa compact: warning: step %ld: %ld contacts read rho at the law's cap "
                   "(rho_cap); the law's stiffness is capped there\n",
                   clock_.step, t_.capped);
  }

  // A thread's mark for this force pass: set with release, awaited with acquire.
  struct alignas(64) Stamp {
    long pass = -1;
  };
  void stamp(Stamp& s) const { std::atomic_ref<long>(s.pass).store(pass_, std::memory_order_release); }
  void await(Stamp& s) const {
    while (std::atomic_ref<long>(s.pass).load(std::memory_order_acquire) != pass_) cpu_relax();
  }

  // 5. Integration, one pass over each force-pass thread's particles [row_first_[t], next),
  // on that thread, each part reading what the part before it just wrote on the same core:
  // the rows completed in its own buffer (gather_rows); semi-implicit Euler with Cundall's
  // local damping (on the torques too, with friction); the periodic cell's remap
  // (plan_boundary); and what the next stages read of the new state (the largest move since
  // the neighbour build, the critical stiffness, whether any contact touches). Each part does
  // what its own pass over the particles did, operation by operation (the same bits); four
  // passes a step cost two threads more in hand-overs and in rows read from the other core
  // than the work they split (bench/README.md). In the force pass's region (forces) unless
  // the servo's strain needed the whole force pass first; then here, one region of its own.
  void integrate() {
    const std::size_t n = p_.size(), count = row_first_.size();
    for_static_chunks(static_cast<int>(count), count, [&](int t, std::size_t, std::size_t) {
      integrate_rows(t, row_first_[t], t + 1 < static_cast<int>(count) ? row_first_[t + 1] : n, false);
    });
  }

  // Thread t's particles [b, e): first those whose rows no earlier thread touched (complete
  // after t's own force pass, and read by no other thread's), then, once the earlier threads
  // have summed their faces (`wait`), the rest with the earlier threads' sums added: the
  // positions an earlier thread's faces read are not moved under them, and its other contacts
  // read none of t's.
  void integrate_rows(int t, std::size_t b, std::size_t e, bool wait) {
    ForceSums& rows = sums_[t];
    ChunkEnd& end = ends_[t];
    if (wait)
      for (int u = 0; u < t; ++u) await(ready_[u]);  // its flags set
    auto complete = [&](std::size_t i) {
      for (int u = 0; u < t; ++u)
        if (touched_beyond(static_cast<std::size_t>(u), i)) return false;
      return true;
    };
    // Euler and remap of the runs of whole blocks whose rows are complete (or not).
    auto move = [&](bool which) {
      for (std::size_t i = b; i < e;) {
        const bool c = complete(i);
        std::size_t j = std::min(e, (i / kRowBlock + 1) * kRowBlock);
        while (j < e && complete(j) == c) j = std::min(e, (j / kRowBlock + 1) * kRowBlock);
        if (c == which) {
          int bad = -1;
          end.damping += integrate_chunk(rows, i, j, bad);
          if (bad >= 0 && (end.bad < 0 || bad < end.bad)) end.bad = bad;
          if (remap_.any()) remap_chunk(i, j);
        }
        i = j;
      }
    };
    move(true);
    if (wait)
      for (int u = 0; u < t; ++u) await(faced_[u]);
    gather_rows(t, rows, b, e);
    move(false);
    chunk_extremes(rows, b, e, end);
  }

  // The chunks' ends, in chunk order: the first non-finite position stops the run.
  void finish_integration() {
    moved_sq_ = 0.0;
    critical_ = uniform_mass_ ? 0.0 : std::numeric_limits<double>::infinity();
    for (const ChunkEnd& end : ends_) {
      if (end.bad >= 0)
        throw SimulationError(fmt::format("step {}: particle {} has a non-finite position (dt {:.3g} s, "
                                          "stiffness {:.3g} N/m)",
                                          clock_.step, p_.original[end.bad], clock_.dt, stiffness(end.bad)));
      t_.damping_work += end.damping;
      moved_sq_ = std::max(moved_sq_, end.moved_sq);
      critical_ = uniform_mass_ ? std::max(critical_, end.critical) : std::min(critical_, end.critical);
      clock_.have_contact = clock_.have_contact || end.touching;
    }
    fr_.dt = clock_.dt;  // what the tangential springs read next step
  }
  struct ChunkEnd {
    double damping = 0.0, moved_sq = 0.0, critical = 0.0;
    int bad = -1;  // the first particle with a non-finite position
    bool touching = false;
  };

  // The summed stiffness of particle i after the integration (the message, the observer): in
  // the buffer of the force-pass thread whose rows hold it.
  double stiffness(std::size_t i) const {
    const auto t = std::upper_bound(row_first_.begin(), row_first_.end(), i) - row_first_.begin() - 1;
    return sums_[static_cast<std::size_t>(std::max<std::ptrdiff_t>(t, 0))].stiffness[i];
  }

  // Thread t's rows [b, e) completed in its buffer `rows`: each row an earlier thread touched
  // raised by the earlier threads' sums in thread order, added first (the same bits for a
  // thread count: addition commutes, s0 + s1 is s1 + s0). A volume-conserving particle's
  // stiffness is raised by its radius's response after.
  void gather_rows(int t, ForceSums& rows, std::size_t b, std::size_t e) {
    // A row's force (and torque) components: 3 of f, or 6 of ft, added component by component
    // (as Eigen adds a Vector3d).
    constexpr int kComponents = Friction ? 6 : 3;
    auto components = [](ForceSums& s, std::size_t i) -> double* {
      if constexpr (Friction)
        return s.ft[i].data();
      else
        return s.f[i].data();
    };
    for (std::size_t i = b; t > 0 && i < e; ++i) {
      double acc[kComponents] = {}, k = 0.0;
      bool any = false;
      for (int u = 0; u < t; ++u) {
        if (!touched_beyond(static_cast<std::size_t>(u), i)) continue;
        const double* src = components(sums_[u], i);
        for (int q = 0; q < kComponents; ++q) acc[q] = any ? acc[q] + src[q] : src[q];
        k = any ? k + sums_[u].stiffness[i] : sums_[u].stiffness[i];
        any = true;
      }
      if (!any) {  // only the blocks an earlier thread touched
        i = std::min(e, (i / kRowBlock + 1) * kRowBlock) - 1;
        continue;
      }
      double* row = components(rows, i);
      for (int q = 0; q < kComponents; ++q) row[q] = acc[q] + row[q];
      rows.stiffness[i] = k + rows.stiffness[i];
    }
    if (law_.volume_conserving)
      for (std::size_t i = b; i < e; ++i) rows.stiffness[i] *= 1.0 + gain_[i];
  }

  // Euler and damping of particles [b, e); returns the damping's work, `bad` the first particle
  // with a non-finite position. Plain pointers that cannot alias and no branch on the data, in
  // free functions that GCC vectorizes: the particles' updates are independent (the loop was
  // bound by the latency of their divisions). The arithmetic is the same, operation by
  // operation; only the damping's work is summed in another order (by lane).
  double integrate_chunk(const ForceSums& rows, std::size_t b, std::size_t e, int& bad) {
    static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));  // x, v, f as flat arrays
    const double dt = clock_.dt, c = opt_.local_damping;
    double* const x = p_.x[b].data();
    double* const v = p_.v[b].data();
    double work = 0.0;
    bool finite = true;
    if constexpr (Friction)
      work = integrate_rotating(x, v, p_.w[b].data(), rows.ft[b].data(), p_.vw[b].data(), &p_.m[b],
                                &p_.inv_inertia[b], e - b, dt, c, finite);
    else if (uniform_mass_)  // one mass: over 3 n components
      work = integrate_equal_masses(x, v, rows.f[b].data(), 3 * (e - b), p_.m[0], dt, c, finite);
    else
      work = integrate_particles(x, v, rows.f[b].data(), &p_.m[b], e - b, dt, c, finite);
    if (!finite)  // the first particle that went, for the message
      for (std::size_t i = b; i < e && bad < 0; ++i)
        if (!p_.x[i].allFinite()) bad = static_cast<int>(i);
    return work;
  }

  // The periodic cell's affine remap x_a -> lo_a + (x_a - lo_a) lambda_a of every position kept
  // of particles [b, e) (the particle, the neighbour list's last build, the last tessellation
  // when a law reads it), over the axes that moved.
  void remap_chunk(std::size_t b, std::size_t e) {
    auto& x_tess = density_.tessellated_positions();
    const bool tess = !x_tess.empty();
    const Eigen::Vector3d lo = box_.lo;
    const auto& lambda = remap_.lambda;
    const auto& moved = remap_.moved;
    if (moved[0] && moved[1] && moved[2]) {  // isostatic: the same operations, in SIMD lanes
      remap_every_axis(p_.x[b].data(), e - b, lo, lambda);
      remap_every_axis(nb_.x_build[b].data(), e - b, lo, lambda);
      if (tess) remap_every_axis(x_tess[b].data(), e - b, lo, lambda);
      return;
    }
    for (std::size_t i = b; i < e; ++i)
      for (int a = 0; a < 3; ++a) {
        if (!moved[a]) continue;
        p_.x[i][a] = lo[a] + (p_.x[i][a] - lo[a]) * lambda[a];
        nb_.x_build[i][a] = lo[a] + (nb_.x_build[i][a] - lo[a]) * lambda[a];
        if (tess) x_tess[i][a] = lo[a] + (x_tess[i][a] - lo[a]) * lambda[a];
      }
  }

  // What the next stages read of particles [b, e): the largest move since the neighbour build
  // (as NeighbourList::largest_move_sq), the critical stiffness (the largest K, or with masses
  // of their own the smallest m / K), and whether any contact touches.
  void chunk_extremes(const ForceSums& rows, std::size_t b, std::size_t e, ChunkEnd& end) const {
    double moved = 0.0, k_max = 0.0, ratio = std::numeric_limits<double>::infinity();
    bool touching = false;
    for (std::size_t i = b; i < e; ++i) {
      moved = std::max(moved, nb_.move_sq(p_, i));
      const double k = rows.stiffness[i];
      touching = touching || k > 0;
      if (uniform_mass_)
        k_max = std::max(k_max, k);
      else if (k > 0)
        ratio = std::min(ratio, p_.m[i] / k);
    }
    end.moved_sq = moved;
    end.critical = uniform_mass_ ? k_max : ratio;
    end.touching = touching;
  }

  // The (v, w) rows of the tangential pass from v and w (start, resume; the integration keeps
  // them after that).
  void sync_vw() {
    p_.vw.resize(p_.v.size());
    for (std::size_t i = 0; i < p_.v.size(); ++i)
      p_.vw[i] = {{p_.v[i][0], p_.v[i][1], p_.v[i][2], p_.w[i][0], p_.w[i][1], p_.w[i][2], 0.0, 0.0}};
  }

  // Strain of each axis this step: fixed, or (servo) shared out so that each axis's stress
  // moves towards the mean: an axis carrying more than the mean strains less. The mean strain
  // per step is kept, so the density path is that of the strain-controlled run.
  std::array<double, 3> axis_strain() const {
    std::array<double, 3> strain{};
    if (clock_.phase != Phase::compress) {  // the press cycle draws walls back, or holds
      if (clock_.phase == Phase::unload) strain[2] = -opt_.strain_per_step;
      // Released, the compact grows axially too (the strain the die wall's friction held):
      // the punch follows it out.
      if (clock_.phase == Phase::release) strain = {-opt_.strain_per_step, -opt_.strain_per_step, -opt_.strain_per_step};
      return strain;
    }
    for (int a = 0; a < 3; ++a) strain[a] = loaded_[a] ? opt_.strain_per_step : 0.0;
    if (!(opt_.servo && opt_.loading == PathKind::isostatic)) return strain;
    const Eigen::Vector3d Ls = box_.size();
    std::array<double, 3> sigma{};
    for (int a = 0; a < 3; ++a)
      sigma[a] = box_.is_periodic ? t_.love_weber[a] / Ls.prod()
                                  : 0.5 * (t_.wall_force[2 * a] + t_.wall_force[2 * a + 1]) / (Ls.prod() / Ls[a]);
    const double mean = (sigma[0] + sigma[1] + sigma[2]) / 3.0;
    if (mean > 0) {
      std::array<double, 3> w{};
      for (int a = 0; a < 3; ++a)
        w[a] = std::clamp(1.0 + opt_.servo_gain * (mean - sigma[a]) / mean, 0.0, 2.0);
      const double sum = w[0] + w[1] + w[2];
      for (int a = 0; a < 3; ++a) strain[a] = opt_.strain_per_step * 3.0 * w[a] / sum;
    }
    return strain;
  }

  // 4. Boundary: this step's strain of each axis, and the periodic cell's affine remap of
  // every position kept, which the integration applies (plan_boundary, before the force pass
  // when the strain does not read it); then the walls move in, or the cell shrinks, and the
  // boundary's work (move_boundary, after the force pass, which reads the box as it was).
  bool strain_reads_forces() const {
    return clock_.phase == Phase::compress && opt_.servo && opt_.loading == PathKind::isostatic;
  }
  void plan_boundary() {
    strain_ = axis_strain();
    remap_ = {};
    for (int a = 0; a < 3; ++a) {
      lambda_[a] = std::exp(-strain_[a]);
      if (!box_.is_periodic || !axis_moves(a)) continue;
      remap_.lambda[a] = lambda_[a];
      remap_.moved[a] = true;
    }
  }
  bool axis_moves(int a) const { return loaded_[a] || strain_[a] != 0.0; }
  void move_boundary() {
    fr_.remap = {};
    double largest = 0.0;
    for (int a = 0; a < 3; ++a) {
      largest = std::max(largest, std::abs(strain_[a]));
      if (!axis_moves(a)) continue;
      const double lambda = lambda_[a];
      if (box_.is_periodic) fr_.remap[a] = 1.0 / lambda - 1.0;
      const double L = box_.hi[a] - box_.lo[a];
      if (box_.is_periodic) {
        box_.hi[a] = box_.lo[a] + L * lambda;
        t_.wall_work += t_.love_weber[a] * (1.0 - lambda);  // stress x volume change
      } else if (opt_.single_action && a == 2) {  // the bottom punch stays
        const double move = L * (1.0 - lambda);
        box_.hi[a] -= move;
        t_.wall_work += t_.wall_force[2 * a + 1] * move;
      } else {
        const double move = 0.5 * L * (1.0 - lambda);
        box_.lo[a] += move;
        box_.hi[a] -= move;
        t_.wall_work += (t_.wall_force[2 * a] + t_.wall_force[2 * a + 1]) * move;
      }
    }
    clock_.strain += largest;  // bounds wall motion
  }

  // 6. Time: the step taken, and the next step from the largest critical stiffness per
  // particle, dt = safety min_i sqrt(m_i / K_i), growing by at most 10 % a step.
  void advance_clock() {
    clock_.time += clock_.dt;
    ++clock_.step;
    if (opt_.fixed_dt > 0) return;
    // From the integration's pass (chunk_extremes). Equal masses: min_i m / K_i is m / max_i
    // K_i bit for bit (a correctly rounded division is monotonic in K), one division a step
    // instead of one a particle.
    double ratio = critical_;
    if (uniform_mass_) ratio = critical_ > 0 ? p_.m[0] / critical_ : std::numeric_limits<double>::infinity();
    const double target = std::isfinite(ratio) ? std::min(dt_ceiling_, opt_.dt_safety * std::sqrt(ratio)) : dt_ceiling_;
    clock_.dt = std::min(target, 1.1 * clock_.dt);
  }

  // The test and study hook; false stops the run.
  bool observe() {
    if (!hooks_.observer) return true;
    int active = 0;
    for (int i = 0; i < p_.size(); ++i) active += stiffness(i) > 0;
    if (hooks_.observer(clock_.step, clock_.time, p_.in_input_order(p_.x), p_.in_input_order(p_.v), active))
      return true;
    res_.stop_reason = "stopped by the observer";
    measure(density());
    return false;
  }

  // The on_point hook asked to stop at the last curve point (checked where a point can have
  // been taken: before a step, and after a press cycle's phase change).
  bool stopped_at_point() {
    if (!point_stop_) return false;
    if (!res_.reached_target && res_.stop_reason.empty())
      res_.stop_reason = fmt::format("stopped by the point callback at density {:.4f}", res_.curve.back().density);
    return true;
  }

  // 7. Measurement at density intervals.
  void measure_if_due() {
    if (clock_.phase != Phase::compress) {
      if ((clock_.step - clock_.phase_start) % opt_.cycle_output_steps == 0) measure(density());
      return;
    }
    const double d = density();
    if (d >= clock_.next_output + opt_.output_drho) {
      measure(d);
      clock_.next_output = d;
    }
  }

  void measure(double d) {
    Measurement m;
    m.step = clock_.step;
    m.time = clock_.time;
    m.dt = clock_.dt;
    m.density = d;
    const Eigen::Vector3d L = box_.size();
    const double V = L.prod();
    for (int a = 0; a < 3; ++a) m.love_weber[a] = t_.love_weber[a] / V;
    for (int w = 0; w < 6; ++w) m.wall_stress[w] = box_.is_periodic ? 0.0 : wall_stress(w);
    m.coordination = 2.0 * t_.pair_contacts / p_.size();
    double ke = 0.0;
    for (int i = 0; i < p_.size(); ++i) ke += 0.5 * p_.m[i] * p_.v[i].squaredNorm();
    if constexpr (Friction) {
      for (int i = 0; i < p_.size(); ++i) ke += 0.5 * p_.inertia[i] * p_.w[i].squaredNorm();
      m.friction_work = t_.friction_work;
      if (!box_.is_periodic)
        for (int w = 0; w < 6; ++w)
          for (int a = 0; a < 3; ++a) m.wall_shear[w][a] = t_.wall_shear[w][a] / wall_area(w);
    }
    m.kinetic_energy = ke;
    m.wall_work = t_.wall_work;
    m.contact_work = t_.contact_work;
    m.damping_work = t_.damping_work;
    const double pm = (m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3;
    const double rate = opt_.strain_per_step / clock_.dt;
    m.inertial_number = pm > 0 ? rate * 2 * p_.r_max * std::sqrt(mat_.density * opt_.mass_scale / pm) : 0.0;
    m.tessellations = density_.stats().tessellations;
    m.neighbour_builds = nb_.builds;
    const auto& rho = density_.rho();
    m.max_rho_local = *std::max_element(rho.begin(), rho.end());
    m.contacts_at_rho_cap = t_.capped;
    m.phase = int(clock_.phase);
    res_.curve.push_back(m);
    if (hooks_.on_measure)
      hooks_.on_measure(m, p_.in_input_order(p_.x), p_.in_input_order(p_.r), p_.in_input_order(rho));
    if (hooks_.on_point && !point_stop_ && !hooks_.on_point(m)) point_stop_ = true;
  }

  void progress(std::chrono::steady_clock::time_point t0) {
    if (!(opt_.progress_seconds > 0) || seconds_since(last_progress_) <= opt_.progress_seconds) return;
    std::fprintf(stderr, "densa compact: step %ld, density %.4f of %.4f, dt %.3g s, %.0f s\n", clock_.step,
                 density(), opt_.rho_max, clock_.dt, seconds_since(t0));
    last_progress_ = std::chrono::steady_clock::now();
  }

  // Everything a resumed run needs, in file order, for both directions (io/checkpoint.hpp).
  template <class A>
  void state_fields(A& ar) {
    for (double* v : {&clock_.time, &clock_.dt, &t_.wall_work, &clock_.next_output, &clock_.strain,
                      &nb_.strain_build, &t_.contact_work, &t_.damping_work})
      ar.field(*v);
    ar.field(clock_.step);
    ar.field(clock_.have_contact);
    ar.field(nb_.builds);
    ar.field(nb_.reach_build);
    for (Eigen::Vector3d* v : {&box_.lo, &box_.hi}) ar.field(*v);
    for (auto* v : {&p_.x, &p_.v, &nb_.x_build}) ar.field(*v);
    for (auto* v : {&p_.r, &nb_.r_build}) ar.field(*v);
    density_.fields(ar);
    ar.field(nb_.contacts);
    if (nb_.track_states) {
      ar.field(nb_.states);
      ar.field(nb_.retired);
      ar.field(nb_.states_returned);
    }
    ar.field(res_.curve);
    ar.field(res_.rho_cap_steps);
    ar.field(res_.rho_cap_contacts_max);
    ar.field(res_.rho_cap_first_step);
    // The last step's boundary loads: the stop tests and the press cycle's phases read them
    // before the next force pass (a cycle resumed without them left its unloading at once).
    ar.field(t_.wall_force);
    ar.field(t_.love_weber);
    ar.field(t_.wall_shear);
    ar.field(t_.pair_contacts);
    ar.field(t_.capped);
    ar.field(clock_.phase);
    ar.field(clock_.phase_start);
    ar.field(clock_.phase_peak);
    ar.field(res_.cycle);
    ar.field(box_at_peak_);
    if constexpr (Friction) {
      ar.field(nb_.springs);
      ar.field(p_.w);
      for (double* v : {&fr_.dt, &fr_.remap[0], &fr_.remap[1], &fr_.remap[2], &t_.friction_work})
        ar.field(*v);
    }
  }
  void save_checkpoint() {
    io::CheckpointWriter w(kCheckpointMagic, key_);
    state_fields(w);
    w.save(opt_.checkpoint);
  }
  void resume() {
    io::CheckpointReader r(opt_.checkpoint, kCheckpointMagic, key_);
    state_fields(r);
    res_.resumed_from_step = clock_.step;
    if constexpr (Friction) sync_vw();
    if (opt_.progress_seconds > 0)
      std::fprintf(stderr, "densa compact: resumed from %s at step %ld\n", opt_.checkpoint.c_str(), clock_.step);
  }

  CompactionResult finish(std::chrono::steady_clock::time_point t0) {
    const DensityStats st = density_.stats();
    res_.steps = clock_.step;
    res_.tessellations = st.tessellations;
    res_.neighbour_builds = nb_.builds;
    res_.states_returned = nb_.states_returned;
    res_.voronoi_seconds = st.seconds;
    res_.refreshes_skipped = st.refreshes_skipped;
    res_.voronoi_exact_fallbacks = st.exact_fallbacks;
    res_.rho_jump_max = st.jump_max;
    res_.rho_jump_rms = st.jump_rms;
    res_.rho_jump_mean = st.jump_mean;
    res_.predictions = st.predictions;
    res_.wall_seconds = seconds_since(t0);
    return std::move(res_);
  }

  const Packing& packing_;
  const Material& mat_;
  const LawOptions& law_;
  std::vector<std::vector<common::CapPlane>> planes_;  // per particle, volume-conserving runs
  std::vector<double> gain_;  // per particle: beta sum A_k / A_free, the radius's response
  std::vector<double> grown_;  // per particle: the new free radius
  std::vector<std::vector<double>> slopes_;  // per particle and plane: d d_k / d R
  std::vector<std::vector<std::size_t>> owner_;  // per particle: the contact of each plane
  std::vector<char> hidden_;  // per contact: hidden behind another (no force)
  const Params params_;
  const CompactionOptions& opt_;
  const RunHooks& hooks_;
  Particles p_;
  Box box_;
  NeighbourList nb_;
  LocalDensity density_;
  Tallies t_;
  Clock clock_;
  std::vector<ForceSums> sums_;
  std::vector<std::size_t> row_first_;  // the first row each force-pass thread touches
  std::vector<std::vector<char>> beyond_;  // per thread: the blocks after its rows it touches
  long beyond_build_ = -1;                 // the neighbour build beyond_ was made from
  struct CellRemap {  // this step's affine remap of the periodic cell (move_boundary)
    std::array<double, 3> lambda{1.0, 1.0, 1.0};
    std::array<bool, 3> moved{};
    bool any() const { return moved[0] || moved[1] || moved[2]; }
  } remap_;
  std::array<double, 3> strain_{};  // this step's strain of each axis (plan_boundary)
  std::array<double, 3> lambda_{1.0, 1.0, 1.0};  // and its length factor, exp(-strain)
  std::vector<ChunkEnd> ends_;      // per force-pass thread: what its integration found
  std::vector<Stamp> ready_, faced_;  // per force-pass thread: flags set, rows beyond its own summed
  std::vector<std::pair<std::size_t, std::size_t>> faces_;  // per force-pass thread: mark_beyond's faces
  long pass_ = 0;                    // force passes so far (the stamps' value this step)
  double moved_sq_ = -1.0;  // the largest |x - x_build|^2 after the integration (-1: not known)
  double critical_ = 0.0;   // the largest K (equal masses) or smallest m / K, after it
  Eigen::Vector3d box_at_peak_ = Eigen::Vector3d::Ones();  // press cycle: the box at the peak
  FrictionInputs fr_;  // frictional scenes: coefficients, and the last step's motion
  std::array<bool, 3> loaded_{};
  double dt_ceiling_ = 0.0, solid_ = 0.0;
  bool uniform_mass_ = false;  // every particle's mass the same (integrate, advance_clock)
  std::chrono::steady_clock::time_point last_progress_;
  io::CheckpointKey key_;  // every input that changes the result (empty without a checkpoint)
  bool point_stop_ = false;  // the on_point hook returned false
  CompactionResult res_;
};

}  // namespace

void CompactionOptions::validate() const {
  auto bad = [](const char* field, double v, const char* range) {
    throw InputError(fmt::format("compaction option {} = {} is outside the allowed range {}", field,
                                 v, range));
  };
  if (loading == PathKind::custom)
    throw InputError("compaction option loading: the DEM runs the isostatic and die paths only");
  if (!(rho_max > 0 && rho_max < 1)) bad("rho_max", rho_max, "(0, 1)");
  if (!(strain_per_step > 0 && strain_per_step < 1e-2)) bad("strain_per_step", strain_per_step, "(0, 0.01)");
  if (!(dt_safety > 0 && dt_safety < 1.4)) bad("dt_safety", dt_safety, "(0, 1.4)");
  if (!(fixed_dt >= 0)) bad("fixed_dt", fixed_dt, "[0, inf)");
  if (!(stress_max >= 0)) bad("stress_max", stress_max, "[0, inf) Pa");
  if (!(punch_stress_max >= 0)) bad("punch_stress_max", punch_stress_max, "[0, inf) Pa");
  if ((cycle || punch_stress_max > 0) && loading != PathKind::die)
    throw InputError("compaction options cycle and punch_stress_max need the die path");
  if (hold_steps < 0) bad("hold_steps", double(hold_steps), "[0, inf)");
  if (!(release_fraction > 0 && release_fraction < 0.5)) bad("release_fraction", release_fraction, "(0, 0.5)");
  if (cycle_output_steps < 1) bad("cycle_output_steps", double(cycle_output_steps), "[1, inf)");
  if (threads < 1 || threads > 256) bad("threads", threads, "[1, 256]");
  if (!(local_damping >= 0 && local_damping < 1)) bad("local_damping", local_damping, "[0, 1)");
  if (!(viscous_damping >= 0 && viscous_damping < 1)) bad("viscous_damping", viscous_damping, "[0, 1)");
  if (!(mass_scale >= 1)) bad("mass_scale", mass_scale, "[1, inf)");
  if (!(skin > 0 && skin <= 2)) bad("skin", skin, "(0, 2] (in smallest radii)");
  if (!(friction >= 0 && friction <= 2)) bad("friction", friction, "[0, 2]");
  if (!(wall_friction >= 0 && wall_friction <= 2)) bad("wall_friction", wall_friction, "[0, 2]");
  if (!(punch_friction >= 0 && punch_friction <= 2)) bad("punch_friction", punch_friction, "[0, 2]");
  if (!(voronoi_displacement > 0)) bad("voronoi_displacement", voronoi_displacement, "(0, inf)");
  if (!(voronoi_volume > 0)) bad("voronoi_volume", voronoi_volume, "(0, inf)");
  if (voronoi_every < 0) bad("voronoi_every", voronoi_every, "[0, inf)");
  if (!(servo_gain > 0 && servo_gain <= 1000)) bad("servo_gain", servo_gain, "(0, 1000]");
  if (single_action && loading != PathKind::die)
    throw InputError("compaction option single_action (only the top punch moves) needs the die path");
  if (servo && loading != PathKind::isostatic)
    throw InputError("compaction option servo (equal axis stresses) needs the isostatic path");
  if (!(output_drho > 0 && output_drho < 0.5)) bad("output_drho", output_drho, "(0, 0.5)");
  if (max_steps < 1) bad("max_steps", double(max_steps), "[1, inf)");
  if (!(checkpoint_seconds > 0)) bad("checkpoint_seconds", checkpoint_seconds, "(0, inf)");
  if (resume && checkpoint.empty()) throw InputError("compaction: resume needs a checkpoint file");
}

laws::Description CompactionOptions::describe() const {
  auto num = [](double v) { return laws::number(v, 17); };
  // Not here: max_steps (a budget: a run stopped by it continues), progress, checkpoint file
  // and interval, resume.
  return {{"loading", std::string(path_name(loading))},
          {"single_action", single_action ? "on" : "off"},
          {"rho_max", num(rho_max)},
          {"servo", servo ? "on" : "off"},
          {"servo_gain", num(servo_gain)},
          {"stress_max", num(stress_max)},
          {"punch_stress_max", num(punch_stress_max)},
          {"cycle", cycle ? "on" : "off"},
          {"hold_steps", std::to_string(hold_steps)},
          {"release_fraction", num(release_fraction)},
          {"cycle_output_steps", std::to_string(cycle_output_steps)},
          {"strain_per_step", num(strain_per_step)},
          {"dt_safety", num(dt_safety)},
          {"fixed_dt", num(fixed_dt)},
          {"local_damping", num(local_damping)},
          {"viscous_damping", num(viscous_damping)},
          {"mass_scale", num(mass_scale)},
          {"skin", num(skin)},
          {"friction", num(friction)},
          {"wall_friction", num(wall_friction)},
          {"punch_friction", num(punch_friction)},
          {"voronoi_displacement", num(voronoi_displacement)},
          {"voronoi_volume", num(voronoi_volume)},
          {"voronoi_predict", voronoi_predict ? "on" : "off"},
          {"voronoi_every", std::to_string(voronoi_every)},
          {"voronoi_skip_below_rho0", voronoi_skip_below_rho0 ? "on" : "off"},
          {"voronoi_backend", std::string(name_of(voronoi::kBackends, voronoi_backend))},
          {"output_drho", num(output_drho)},
          {"threads", std::to_string(threads)},
          {"sort_particles", sort_particles ? "on" : "off"}};
}

CompactionResult run_compaction(const Packing& packing, const Material& mat, const LawOptions& law,
                                const CompactionOptions& opt, const RunHooks& hooks) {
  opt.validate();
  mat.validate();
  law.validate();
  packing.validate();
  const bool all_periodic = packing.periodic[0] && packing.periodic[1] && packing.periodic[2];
  const bool all_walls = !packing.periodic[0] && !packing.periodic[1] && !packing.periodic[2];
  if (!all_periodic && !all_walls)
    throw InputError("compaction: the box must be periodic along all axes or walled on all sides");
  if (all_periodic && (opt.cycle || opt.punch_stress_max > 0 || opt.single_action))
    throw InputError("compaction options cycle, punch_stress_max and single_action need a die "
                     "between walls; the packing is periodic");
  if (!(opt.rho_max > packing.density()))
    throw InputError(fmt::format("compaction: rho_max = {} must exceed the packing's density {:.4f}",
                                 opt.rho_max, packing.density()));
  // The law is chosen once: every stage below is compiled for it.
  return laws::visit_law<double>(make_law_model(law, mat), [&](auto row, const auto& params) {
    using Row = decltype(row);
    if (opt.frictional()) return Compaction<Row, true>(packing, mat, law, params, opt, hooks).run();
    return Compaction<Row, false>(packing, mat, law, params, opt, hooks).run();
  });
}

}  // namespace densa::engine
