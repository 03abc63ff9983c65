#include "dem/engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <numeric>
#include <sstream>

#include "dem/error.hpp"
#include "dem/io/curve_file.hpp"
#include "dem/parallel.hpp"
#include "dem/voronoi.hpp"

namespace densa::dem {
namespace {

// Per-contact history of the normal laws (one slot per law; a tangential law would add its own).
struct ContactHistory {
  laws::StorakersState<double> storakers;
  laws::HarthongState<double> harthong;
  double last_delta = 0.0, last_force = 0.0;  // for the contact work (trapezoid in delta)
  bool seen = false;
};

struct Contact {
  int i = 0, j = 0;                 // particles; j < 0: wall -(j + 1) in 0..5
  std::array<int, 3> shift{0, 0, 0};  // periodic image of j: x_j + shift * L
  ContactHistory history;
  bool operator<(const Contact& o) const {
    return std::tie(i, j, shift) < std::tie(o.i, o.j, o.shift);
  }
  bool same_pair(const Contact& o) const { return i == o.i && j == o.j && shift == o.shift; }
};

struct State {
  std::vector<Eigen::Vector3d> x, v, f, x_build, x_tess;
  std::vector<double> r, m, stiffness, rho_local, rho_tess;
  VoronoiResult cells;  // power cells at the last tessellation, with their derivatives
  std::vector<Eigen::Vector3d> u;  // displacement off the box's affine map since then
  // The last first-order update (at a tessellation: its own cells): u then, rho then, box
  // volume then; updates made.
  std::vector<Eigen::Vector3d> u_pred;
  std::vector<double> rho_pred;
  double volume_pred = 0.0;
  long predictions = 0;
  // rho jump at refreshes (the value the law used against the new tessellation's): max, sum of
  // squares, particles counted
  double rho_jump_max = 0.0, rho_jump_sum2 = 0.0, rho_jump_sum = 0.0;
  long rho_jump_count = 0;
  double voronoi_margin = 0.0;  // image layer the last tessellation needed
  long refreshes_skipped = 0;  // steps whose refresh was not needed: cells certainly below rho0
  double volume_tess = 0.0;  // box volume at the last tessellation
  Eigen::Vector3d lo_tess, hi_tess;  // box at the last tessellation
  Eigen::Vector3d lo, hi;
  std::array<bool, 3> periodic{};
  bool is_periodic = false;
  double strain_build = 0.0, strain_tess = 0.0;  // accumulated strain at the last build/tessellation
  double strain = 0.0;                           // accumulated log strain of the loaded axes
  std::vector<Contact> contacts;
  double r_min = 0, r_max = 0, skin = 0;
  long builds = 0, tessellations = 0;
  double voronoi_seconds = 0.0;
  std::array<double, 6> wall_force{};
  std::array<double, 3> love_weber{};
  double contact_work = 0.0, damping_work = 0.0;  // energy bookkeeping [J]
  int pair_contacts = 0;
  int threads = 1;  // of every per-particle and per-contact pass
  std::vector<int> original;  // input index of each (spatially sorted) particle
};

Eigen::Vector3d size_of(const State& s) { return s.hi - s.lo; }

// Particles in Morton order of a grid of cells 2 R_max wide: neighbours sit close in memory,
// so the force pass reads positions from cache (input order is arbitrary, e.g. a packer's).
std::vector<int> spatial_order(const Packing& p) {
  const Eigen::Vector3d L = p.hi - p.lo;
  const double width = 2 * *std::max_element(p.radii.begin(), p.radii.end());
  auto spread = [](std::uint64_t v) {  // 21 bits -> every third bit
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  std::vector<std::pair<std::uint64_t, int>> key(p.centres.size());
  for (std::size_t i = 0; i < p.centres.size(); ++i) {
    std::uint64_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const double c = std::clamp((p.centres[i][a] - p.lo[a]) / width, 0.0, L[a] / width);
      code |= spread(static_cast<std::uint64_t>(c)) << a;
    }
    key[i] = {code, static_cast<int>(i)};
  }
  std::sort(key.begin(), key.end());
  std::vector<int> order(key.size());
  for (std::size_t k = 0; k < key.size(); ++k) order[k] = key[k].second;
  return order;
}

// Candidate contacts within r_i + r_j + skin, and walls within r + skin; history carried over.
void build_neighbours(State& s) {
  std::vector<Contact> fresh;
  const Eigen::Vector3d L = size_of(s);
  const int n = static_cast<int>(s.x.size());
  // Wrap periodic positions into the box (the grid needs it), and keep the contacts' image
  // shifts consistent so their history survives: x_i + w_i L changes shift s to s + w_i - w_j.
  if (s.is_periodic) {
    std::vector<std::array<int, 3>> w(n, {0, 0, 0});
    bool any = false;
    for (int i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) {
        const int k = -static_cast<int>(std::floor((s.x[i][a] - s.lo[a]) / L[a]));
        if (k != 0) {
          w[i][a] = k;
          s.x[i][a] += k * L[a];
          s.x_tess[i][a] += k * L[a];
          any = true;
        }
      }
    if (any) {
      for (auto& c : s.contacts)
        if (c.j >= 0)
          for (int a = 0; a < 3; ++a) c.shift[a] += w[c.i][a] - w[c.j][a];
      std::sort(s.contacts.begin(), s.contacts.end());
    }
  }
  const double reach = 2 * s.r_max + s.skin;
  std::array<int, 3> layers{0, 0, 0};
  for (int a = 0; a < 3; ++a)
    if (s.periodic[a]) layers[a] = static_cast<int>(std::ceil(reach / L[a]));
  // Uniform grid of cells at least `reach` wide; small systems or cells fall back to all pairs.
  std::array<int, 3> nc;
  for (int a = 0; a < 3; ++a) nc[a] = std::max(1, static_cast<int>(L[a] / reach));
  const bool grid = n > 64 && nc[0] >= 3 && nc[1] >= 3 && nc[2] >= 3;
  // A pair (j >= i) with j's image shift sh, once: a particle meets each of its own images
  // once, from the lexicographically positive shift.
  auto try_pair = [&](int i, int j, const std::array<int, 3>& sh, std::vector<Contact>& out) {
    if (i == j && std::make_tuple(sh[0], sh[1], sh[2]) <= std::make_tuple(0, 0, 0)) return;
    const Eigen::Vector3d d = s.x[j] + Eigen::Vector3d(sh[0] * L[0], sh[1] * L[1], sh[2] * L[2]) - s.x[i];
    if (d.norm() < s.r[i] + s.r[j] + s.skin) out.push_back({i, j, sh, {}});
  };
  if (!grid) {
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j)
        for (int a = -layers[0]; a <= layers[0]; ++a)
          for (int b = -layers[1]; b <= layers[1]; ++b)
            for (int c = -layers[2]; c <= layers[2]; ++c) try_pair(i, j, {a, b, c}, fresh);
  } else {
    // Cells as one array sorted by cell (counting sort); the candidate search runs in chunks
    // of particles, each into its own list, joined in chunk order.
    const int cells = nc[0] * nc[1] * nc[2];
    auto cell_index = [&](const Eigen::Vector3d& p, int a) {
      return std::clamp(static_cast<int>((p[a] - s.lo[a]) / L[a] * nc[a]), 0, nc[a] - 1);
    };
    std::vector<int> cell(n), start(cells + 1, 0), order(n);
    for (int i = 0; i < n; ++i) {
      cell[i] = (cell_index(s.x[i], 0) * nc[1] + cell_index(s.x[i], 1)) * nc[2] + cell_index(s.x[i], 2);
      ++start[cell[i] + 1];
    }
    for (int c = 0; c < cells; ++c) start[c + 1] += start[c];
    {
      std::vector<int> fill(start.begin(), start.end() - 1);
      for (int i = 0; i < n; ++i) order[fill[cell[i]]++] = i;
    }
    std::vector<std::vector<Contact>> part(chunk_count(s.threads, n));
    for_chunks(s.threads, n, [&](int t, std::size_t b, std::size_t e) {
      auto& out = part[t];
      for (int i = static_cast<int>(b); i < static_cast<int>(e); ++i) {
        const int c = cell[i];
        const int ci[3] = {c / (nc[1] * nc[2]), (c / nc[2]) % nc[1], c % nc[2]};
        for (int da = -1; da <= 1; ++da)
          for (int db = -1; db <= 1; ++db)
            for (int dc = -1; dc <= 1; ++dc) {
              int q[3] = {ci[0] + da, ci[1] + db, ci[2] + dc};
              std::array<int, 3> sh{0, 0, 0};
              bool skip = false;
              for (int a = 0; a < 3; ++a) {
                if (q[a] < 0) {
                  if (!s.periodic[a]) skip = true;
                  q[a] += nc[a];
                  sh[a] = -1;
                } else if (q[a] >= nc[a]) {
                  if (!s.periodic[a]) skip = true;
                  q[a] -= nc[a];
                  sh[a] = 1;
                }
              }
              if (skip) continue;
              const int qc = (q[0] * nc[1] + q[1]) * nc[2] + q[2];
              for (int k = start[qc]; k < start[qc + 1]; ++k)
                if (order[k] >= i) try_pair(i, order[k], sh, out);
            }
      }
    });
    std::size_t total = 0;
    for (const auto& pc : part) total += pc.size();
    fresh.reserve(total + 6 * static_cast<std::size_t>(n));
    for (auto& pc : part) fresh.insert(fresh.end(), pc.begin(), pc.end());
  }
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      if (s.periodic[a]) continue;
      if (s.x[i][a] - s.lo[a] < s.r[i] + s.skin) fresh.push_back({i, -(2 * a + 1), {0, 0, 0}, {}});
      if (s.hi[a] - s.x[i][a] < s.r[i] + s.skin) fresh.push_back({i, -(2 * a + 2), {0, 0, 0}, {}});
    }
  std::sort(fresh.begin(), fresh.end());
  // Carry the history of pairs that stay (both lists are sorted).
  std::size_t k = 0;
  for (auto& c : fresh) {
    while (k < s.contacts.size() && s.contacts[k] < c) ++k;
    if (k < s.contacts.size() && s.contacts[k].same_pair(c)) c.history = s.contacts[k].history;
  }
  s.contacts = std::move(fresh);
  s.x_build = s.x;
  s.strain_build = s.strain;
  ++s.builds;
}

bool needs_rebuild(const State& s) {
  const double worst = std::sqrt(largest_of(s.threads, s.x.size(), 0.0, [&](std::size_t i) {
    return (s.x[i] - s.x_build[i]).squaredNorm();
  }));
  // The loaded boundary moved by (strain since the build) x (box size) at most.
  const double boundary = (s.strain - s.strain_build) * size_of(s).maxCoeff();
  return 2 * worst + boundary > s.skin;
}

void tessellate(State& s) {
  const auto t0 = std::chrono::steady_clock::now();
  VoronoiBox box{s.lo, s.hi, s.periodic};
  std::vector<Eigen::Vector3d> c = s.x;
  for (auto& p : c)  // wrap periodic axes into the box
    for (int a = 0; a < 3; ++a)
      if (s.periodic[a]) p[a] = s.lo[a] + std::fmod(std::fmod(p[a] - s.lo[a], (s.hi - s.lo)[a]) + (s.hi - s.lo)[a], (s.hi - s.lo)[a]);
  // The last certified layer, widened a little, is usually enough again (cells change slowly).
  const auto res = power_cells(c, s.r, box, 1.1 * s.voronoi_margin, s.threads);
  s.voronoi_margin = res.needed_margin;
  for (std::size_t i = 0; i < s.x.size(); ++i)
    s.rho_tess[i] = 4.0 / 3.0 * std::numbers::pi * s.r[i] * s.r[i] * s.r[i] / res.volume[i];
  if (s.tessellations > 0)  // how far the rho the law read had drifted from the cells
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double jump = std::abs(s.rho_tess[i] - s.rho_local[i]);
      s.rho_jump_max = std::max(s.rho_jump_max, jump);
      s.rho_jump_sum2 += jump * jump;
      s.rho_jump_sum += s.rho_tess[i] - s.rho_local[i];
      ++s.rho_jump_count;
    }
  s.cells = res;
  s.rho_local = s.rho_tess;
  s.rho_pred = s.rho_tess;
  s.u_pred.assign(s.x.size(), Eigen::Vector3d::Zero());
  s.volume_tess = size_of(s).prod();
  s.volume_pred = s.volume_tess;
  s.lo_tess = s.lo;
  s.hi_tess = s.hi;
  s.x_tess = s.x;
  s.strain_tess = s.strain;
  ++s.tessellations;
  s.voronoi_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// What the force pass accumulates; one per thread when the pass is split (cache-line aligned:
// two threads' sums must not share a line).
struct alignas(64) ForceSums {
  std::vector<Eigen::Vector3d> f;
  std::vector<double> stiffness;
  std::array<double, 6> wall_force{};
  std::array<double, 3> love_weber{};
  double contact_work = 0.0;
  int pair_contacts = 0;
  void reset(std::size_t n) {
    f.assign(n, Eigen::Vector3d::Zero());
    stiffness.assign(n, 0.0);
    wall_force.fill(0.0);
    love_weber.fill(0.0);
    contact_work = 0.0;
    pair_contacts = 0;
  }
};

// Contact forces of contacts [begin, end) for one law (chosen at compile time).
template <class P>
void force_range(State& s, const P& params, double viscous, double dt, long step,
                 std::size_t begin, std::size_t end, ForceSums& acc) {
  const Eigen::Vector3d L = size_of(s);
  // Scalar sums in locals, not through `acc` (whose stores the compiler cannot keep in
  // registers next to the force array's).
  Eigen::Vector3d* const fo = acc.f.data();
  double* const ko = acc.stiffness.data();
  std::array<double, 6> wall_force{};
  std::array<double, 3> love_weber{};
  double contact_work = 0.0;
  int pair_contacts = 0;
  for (std::size_t ci = begin; ci < end; ++ci) {
    auto& c = s.contacts[ci];
    const int i = c.i;
    Eigen::Vector3d n;
    double delta, r_star, rho, branch_len;
    int axis = -1;
    if (c.j >= 0) {
      const Eigen::Vector3d d = s.x[c.j] + Eigen::Vector3d(c.shift[0] * L[0], c.shift[1] * L[1], c.shift[2] * L[2]) - s.x[i];
      branch_len = d.norm();
      delta = s.r[i] + s.r[c.j] - branch_len;
      n = d / branch_len;
      r_star = s.r[i] * s.r[c.j] / (s.r[i] + s.r[c.j]);
      rho = 0.5 * (s.rho_local[i] + s.rho_local[c.j]);
    } else {  // wall: mirror rule
      const int w = -c.j - 1;
      axis = w / 2;
      const double gap = (w % 2 == 0) ? s.x[i][axis] - s.lo[axis] : s.hi[axis] - s.x[i][axis];
      n = Eigen::Vector3d::Zero();
      n[axis] = (w % 2 == 0) ? -1.0 : 1.0;  // from the particle towards the wall
      const auto g = laws::wall_geometry(s.r[i], gap);
      delta = g.delta;
      r_star = g.r_star;
      rho = s.rho_local[i];
      branch_len = gap;
    }
    double force = 0.0, k = 0.0;
    if constexpr (std::is_same_v<P, laws::HertzParams<double>>) {
      const auto o = laws::hertz(delta, r_star, params);
      force = o.force;
      k = o.critical_stiffness;
    } else if constexpr (std::is_same_v<P, laws::StorakersParams<double>>) {
      const auto o = laws::storakers(delta, r_star, params, c.history.storakers);
      c.history.storakers = o.state;
      force = o.force;
      k = o.critical_stiffness;
    } else {
      const auto o = laws::harthong(delta, r_star, rho, params, c.history.harthong);
      c.history.harthong = o.state;
      force = o.force;
      k = o.critical_stiffness;
    }
    // Work done on the contact (stored elastically or dissipated plastically), trapezoid in
    // delta; a wall contact is half of its mirror pair (delta = 2 delta_w).
    if (c.history.seen)
      contact_work += (c.j >= 0 ? 0.5 : 0.25) * (force + c.history.last_force) *
                          (delta - c.history.last_delta);
    c.history.seen = true;
    c.history.last_delta = delta;
    c.history.last_force = force;
    if (force <= 0.0 && delta <= 0.0) continue;
    // Overlaps beyond 1.5 R (centres nearly crossing) only come from an unstable step.
    if (delta > 1.5 * std::min(s.r[i], c.j >= 0 ? s.r[c.j] : s.r[i]) || !std::isfinite(force))
      throw SimulationError(fmt::format(
          "step {}: contact {}-{} has overlap delta/R = {:.3f} and force {:.3g} N (stiffness {:.3g} "
          "N/m, dt {:.3g} s): the run is unstable; lower dt_safety or the strain per step",
          step, s.original[i], c.j >= 0 ? std::to_string(s.original[c.j]) : "wall" + std::to_string(-c.j - 1),
          delta / s.r[i], force, k, dt));
    if (viscous > 0 && c.j >= 0 && delta > 0) {  // viscous normal damping, fraction of critical
      const double m_eff = s.m[i] * s.m[c.j] / (s.m[i] + s.m[c.j]);
      const double vn = (s.v[c.j] - s.v[i]).dot(n);
      force = std::max(0.0, force - 2.0 * viscous * std::sqrt(m_eff * k) * vn);
    }
    fo[i] -= force * n;
    ko[i] += k;
    if (c.j >= 0) {
      fo[c.j] += force * n;
      ko[c.j] += k;
      for (int a = 0; a < 3; ++a) love_weber[a] += force * n[a] * n[a] * branch_len;
      if (force > 0) ++pair_contacts;
    } else {
      wall_force[-c.j - 1] += force;
      love_weber[axis] += force * branch_len;
    }
  }
  for (int w = 0; w < 6; ++w) acc.wall_force[w] += wall_force[w];
  for (int a = 0; a < 3; ++a) acc.love_weber[a] += love_weber[a];
  acc.contact_work += contact_work;
  acc.pair_contacts += pair_contacts;
}

// The force pass: contacts split into contiguous ranges, one per thread, each summing into its
// own buffer; the buffers are added in thread order, so a run is deterministic for a given
// thread count.
template <class P>
void compute_forces(State& s, const P& params, double viscous, double dt, long step, int threads,
                    std::vector<ForceSums>& sums) {
  const std::size_t n = s.x.size(), nc = s.contacts.size();
  const int t_count = std::max(1, std::min<int>(threads, static_cast<int>(nc / 256) + 1));
  sums.resize(t_count);
  std::vector<std::string> errors(t_count);
#pragma omp parallel for num_threads(t_count) schedule(static, 1)
  for (int t = 0; t < t_count; ++t) {
    sums[t].reset(n);
    try {
      force_range(s, params, viscous, dt, step, nc * t / t_count, nc * (t + 1) / t_count, sums[t]);
    } catch (const std::exception& e) {
      errors[t] = e.what();
    }
  }
  for (const auto& e : errors)
    if (!e.empty()) throw SimulationError(e);
  ForceSums& total = sums[0];
  if (t_count > 1)
    for_chunks(threads, n, [&](int, std::size_t b, std::size_t e) {
      for (int t = 1; t < t_count; ++t)
        for (std::size_t i = b; i < e; ++i) {
          total.f[i] += sums[t].f[i];
          total.stiffness[i] += sums[t].stiffness[i];
        }
    });
  for (int t = 1; t < t_count; ++t) {
    for (int w = 0; w < 6; ++w) total.wall_force[w] += sums[t].wall_force[w];
    for (int a = 0; a < 3; ++a) total.love_weber[a] += sums[t].love_weber[a];
    total.contact_work += sums[t].contact_work;
    total.pair_contacts += sums[t].pair_contacts;
  }
  s.f.swap(total.f);
  s.stiffness.swap(total.stiffness);
  s.wall_force = total.wall_force;
  s.love_weber = total.love_weber;
  s.contact_work += total.contact_work;
  s.pair_contacts = total.pair_contacts;
}

// Checkpoints: the whole state in a binary file (written to .part and renamed), keyed by a
// hash of every input so that a resume with other inputs is refused.
struct Writer {
  std::string buf;
  template <class T>
  void put(const T& v) {
    if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      for (int a = 0; a < 3; ++a) put(v[a]);
    } else if constexpr (std::is_same_v<T, CellFace>) {
      put(v.other);
      put(v.flip);
      put(v.grad_other);
    } else {
      static_assert(std::is_trivially_copyable_v<T>);
      buf.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
  }
  template <class T>
  void put_vec(const std::vector<T>& v) {
    put(v.size());
    for (const auto& e : v) put(e);
  }
  // One field of the state (the same list serves Reader::field).
  template <class T>
  void field(const T& v) { put(v); }
  template <class T>
  void field(const std::vector<T>& v) { put_vec(v); }
};

struct Reader {
  const std::string& buf;
  std::size_t pos = 0;
  std::string file;
  template <class T>
  T get() {
    if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      const double x = get<double>(), y = get<double>(), z = get<double>();
      return {x, y, z};
    } else if constexpr (std::is_same_v<T, CellFace>) {
      CellFace f;
      f.other = get<int>();
      f.flip = get<std::uint8_t>();
      f.grad_other = get<Eigen::Vector3d>();
      return f;
    } else {
      T v;
      if (pos + sizeof v > buf.size()) throw InputError(file + ": truncated checkpoint");
      std::memcpy(static_cast<void*>(&v), buf.data() + pos, sizeof v);
      pos += sizeof v;
      return v;
    }
  }
  template <class T>
  std::vector<T> get_vec() {
    const auto n = get<std::size_t>();
    if (n > buf.size()) throw InputError(file + ": corrupt checkpoint");
    std::vector<T> v(n);
    for (auto& e : v) e = get<T>();
    return v;
  }
  template <class T>
  void field(T& v) { v = get<T>(); }
  template <class T>
  void field(std::vector<T>& v) { v = get_vec<T>(); }
};

std::uint64_t input_hash(const Packing& p, const Material& m, const LawOptions& law,
                         const CompactionOptions& o) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ULL;
  };
  for (const auto& c : p.centres) mix(c.data(), 3 * sizeof(double));
  mix(p.radii.data(), p.radii.size() * sizeof(double));
  const std::string text = fmt::format(
      "{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}", m.sigma0, m.m, m.young, m.poisson,
      m.density, int(law.kind), int(law.h_convention), law.rho_cap,
      law.coeffs ? law.coeffs->a3 + law.coeffs->rho0 : law.rho0, int(o.loading), o.rho_max,
      o.strain_per_step, o.dt_safety, o.local_damping, o.viscous_damping, o.mass_scale, o.skin,
      o.voronoi_displacement + o.voronoi_volume + o.voronoi_every + 10 * o.voronoi_skip_below_rho0 +
          100 * o.sort_particles + 1000 * (o.servo ? o.servo_gain : 0.0) + 1e5 * o.voronoi_predict);
  mix(text.data(), text.size());
  return h;
}

}  // namespace

void CompactionOptions::validate() const {
  auto bad = [](const char* field, double v, const char* range) {
    throw InputError(fmt::format("compaction option {} = {} is outside the allowed range {}", field,
                                 v, range));
  };
  if (!(rho_max > 0 && rho_max < 1)) bad("rho_max", rho_max, "(0, 1)");
  if (!(strain_per_step > 0 && strain_per_step < 1e-2)) bad("strain_per_step", strain_per_step, "(0, 0.01)");
  if (!(dt_safety > 0 && dt_safety < 1.4)) bad("dt_safety", dt_safety, "(0, 1.4)");
  if (!(fixed_dt >= 0)) bad("fixed_dt", fixed_dt, "[0, inf)");
  if (!(stress_max >= 0)) bad("stress_max", stress_max, "[0, inf) Pa");
  if (threads < 1 || threads > 256) bad("threads", threads, "[1, 256]");
  if (!(local_damping >= 0 && local_damping < 1)) bad("local_damping", local_damping, "[0, 1)");
  if (!(viscous_damping >= 0 && viscous_damping < 1)) bad("viscous_damping", viscous_damping, "[0, 1)");
  if (!(mass_scale >= 1)) bad("mass_scale", mass_scale, "[1, inf)");
  if (!(skin > 0 && skin <= 2)) bad("skin", skin, "(0, 2] (in smallest radii)");
  if (!(voronoi_displacement > 0)) bad("voronoi_displacement", voronoi_displacement, "(0, inf)");
  if (!(voronoi_volume > 0)) bad("voronoi_volume", voronoi_volume, "(0, inf)");
  if (voronoi_every < 0) bad("voronoi_every", voronoi_every, "[0, inf)");
  if (!(servo_gain > 0 && servo_gain <= 1000)) bad("servo_gain", servo_gain, "(0, 1000]");
  if (servo && loading != Loading::isostatic)
    throw InputError("compaction option servo (equal axis stresses) needs the isostatic path");
  if (!(output_drho > 0 && output_drho < 0.5)) bad("output_drho", output_drho, "(0, 0.5)");
  if (max_steps < 1) bad("max_steps", double(max_steps), "[1, inf)");
  if (!(checkpoint_seconds > 0)) bad("checkpoint_seconds", checkpoint_seconds, "(0, inf)");
  if (resume && checkpoint.empty()) throw InputError("compaction: resume needs a checkpoint file");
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
  if (!(opt.rho_max > packing.density()))
    throw InputError(fmt::format("compaction: rho_max = {} must exceed the packing's density {:.4f}",
                                 opt.rho_max, packing.density()));
  State s;
  if (opt.sort_particles) {
    s.original = spatial_order(packing);
  } else {
    s.original.resize(packing.centres.size());
    std::iota(s.original.begin(), s.original.end(), 0);
  }
  for (int k : s.original) {
    s.x.push_back(packing.centres[k]);
    s.r.push_back(packing.radii[k]);
  }
  s.lo = packing.lo;
  s.hi = packing.hi;
  s.periodic = packing.periodic;
  s.is_periodic = all_periodic;
  const int n = static_cast<int>(s.x.size());
  s.v.assign(n, Eigen::Vector3d::Zero());
  if (!hooks.initial_velocity.empty()) {
    if (hooks.initial_velocity.size() != s.x.size())
      throw InputError("compaction: initial velocities do not match the particles");
    for (int i = 0; i < n; ++i) s.v[i] = hooks.initial_velocity[s.original[i]];
  }
  // What the hooks see is in the input order.
  auto in_input_order = [&](const auto& v) {
    std::decay_t<decltype(v)> out(v.size());
    for (int i = 0; i < n; ++i) out[s.original[i]] = v[i];
    return out;
  };
  s.f.assign(n, Eigen::Vector3d::Zero());
  s.stiffness.assign(n, 0.0);
  s.rho_local.assign(n, packing.density());
  s.rho_tess = s.rho_local;
  s.volume_tess = (s.hi - s.lo).prod();
  s.lo_tess = s.lo;
  s.hi_tess = s.hi;
  s.x_tess = s.x;
  s.r_min = *std::min_element(s.r.begin(), s.r.end());
  s.r_max = *std::max_element(s.r.begin(), s.r.end());
  s.skin = opt.skin * s.r_min;
  s.threads = opt.threads;
  for (double r : s.r) s.m.push_back(opt.mass_scale * mat.density * 4.0 / 3.0 * std::numbers::pi * r * r * r);
  const double m_min = *std::min_element(s.m.begin(), s.m.end());
  const LawModel<double> model = make_law_model(law, mat);
  const bool reads_rho = laws::law_info(law.kind).reads_local_density;
  double rho0 = 0.0;  // where the law starts to read rho (0: unknown, always refresh)
  if (const auto* h = std::get_if<laws::HarthongParams<double>>(&model)) rho0 = h->coeffs.rho0;
  // Ceiling of the step before contacts stiffen: the critical stiffness of a contact at 1 % of
  // the smallest radius.
  double k_ref = 0.0;
  std::visit([&](const auto& p) {
    using P = std::decay_t<decltype(p)>;
    const double d = 0.01 * s.r_min, rs = 0.5 * s.r_min;
    if constexpr (std::is_same_v<P, laws::HertzParams<double>>) k_ref = laws::hertz(d, rs, p).critical_stiffness;
    else if constexpr (std::is_same_v<P, laws::StorakersParams<double>>) k_ref = laws::storakers(d, rs, p, {}).critical_stiffness;
    else k_ref = laws::harthong(d, rs, 0.5, p, {}).critical_stiffness;
  }, model);
  const double dt_ceiling = opt.dt_safety * std::sqrt(m_min / k_ref);
  const double solid = packing.solid_volume();
  const std::array<bool, 3> loaded = opt.loading == Loading::isostatic
                                         ? std::array<bool, 3>{true, true, true}
                                         : std::array<bool, 3>{false, false, true};
  CompactionResult res;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_progress = t0;
  build_neighbours(s);
  double dt = opt.fixed_dt > 0 ? opt.fixed_dt : dt_ceiling;
  double time = 0.0, wall_work = 0.0, next_output = packing.density();
  long step = 0;
  bool have_contact = false;
  auto measure = [&](double density) {
    Measurement m;
    m.step = step;
    m.time = time;
    m.dt = dt;
    m.density = density;
    const Eigen::Vector3d L = size_of(s);
    const double V = L.prod();
    for (int a = 0; a < 3; ++a) m.love_weber[a] = s.love_weber[a] / V;
    for (int w = 0; w < 6; ++w) {
      const int a = w / 2;
      m.wall_stress[w] = s.is_periodic ? 0.0 : s.wall_force[w] / (V / L[a]);
    }
    m.coordination = 2.0 * s.pair_contacts / n;
    double ke = 0.0;
    for (int i = 0; i < n; ++i) ke += 0.5 * s.m[i] * s.v[i].squaredNorm();
    m.kinetic_energy = ke;
    m.wall_work = wall_work;
    m.contact_work = s.contact_work;
    m.damping_work = s.damping_work;
    const double p = (m.love_weber[0] + m.love_weber[1] + m.love_weber[2]) / 3;
    const double rate = opt.strain_per_step / dt;
    m.inertial_number = p > 0 ? rate * 2 * s.r_max * std::sqrt(mat.density * opt.mass_scale / p) : 0.0;
    m.tessellations = s.tessellations;
    m.neighbour_builds = s.builds;
    m.max_rho_local = *std::max_element(s.rho_local.begin(), s.rho_local.end());
    res.curve.push_back(m);
    if (hooks.on_measure)
      hooks.on_measure(m, in_input_order(s.x), in_input_order(s.r), in_input_order(s.rho_local));
  };
  const std::uint64_t key = input_hash(packing, mat, law, opt);
  // Everything a resumed run needs, in file order; written by a Writer, read back by a Reader.
  auto state_fields = [&](auto& ar) {
    for (double* v : {&time, &dt, &wall_work, &next_output, &s.strain, &s.strain_build,
                      &s.strain_tess, &s.volume_tess, &s.voronoi_seconds})
      ar.field(*v);
    ar.field(step);
    ar.field(s.builds);
    ar.field(s.tessellations);
    int contact_seen = have_contact;
    ar.field(contact_seen);
    have_contact = contact_seen != 0;
    for (Eigen::Vector3d* v : {&s.lo, &s.hi, &s.lo_tess, &s.hi_tess}) ar.field(*v);
    for (auto* v : {&s.x, &s.v, &s.x_tess, &s.x_build}) ar.field(*v);
    ar.field(s.rho_tess);
    ar.field(s.rho_local);
    ar.field(s.cells.volume);
    ar.field(s.cells.surface);
    ar.field(s.cells.grad_self);
    ar.field(s.cells.grad_box);
    ar.field(s.cells.face_start);
    ar.field(s.cells.faces);
    for (double* v : {&s.rho_jump_max, &s.rho_jump_sum2, &s.rho_jump_sum, &s.volume_pred}) ar.field(*v);
    ar.field(s.rho_jump_count);
    ar.field(s.predictions);
    ar.field(s.u_pred);
    ar.field(s.rho_pred);
    ar.field(s.refreshes_skipped);
    ar.field(s.voronoi_margin);
    ar.field(s.contacts);
    ar.field(res.curve);
  };
  auto save_checkpoint = [&] {
    Writer w;
    w.buf = "DENSACK3";
    w.put(key);
    state_fields(w);
    io::write_text_atomic(opt.checkpoint, w.buf);
  };
  if (opt.resume && std::filesystem::exists(opt.checkpoint)) {
    std::ifstream in(opt.checkpoint, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string buf = ss.str();
    if (buf.compare(0, 8, "DENSACK3") != 0)
      throw InputError(opt.checkpoint + ": not a densa checkpoint");
    Reader rd{buf, 8, opt.checkpoint};
    if (rd.get<std::uint64_t>() != key)
      throw InputError(opt.checkpoint + ": checkpoint of a run with other inputs (packing, "
                                        "material, law or options differ); remove it or use "
                                        "the same inputs");
    state_fields(rd);
    res.resumed_from_step = step;
    if (opt.progress_seconds > 0)
      std::fprintf(stderr, "densa compact: resumed from %s at step %ld\n", opt.checkpoint.c_str(), step);
  } else {
    measure(packing.density());
  }
  auto last_checkpoint = std::chrono::steady_clock::now();
  std::vector<ForceSums> force_sums;
  while (true) {
    if (!opt.checkpoint.empty() &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count() >
            opt.checkpoint_seconds) {
      save_checkpoint();
      last_checkpoint = std::chrono::steady_clock::now();
    }
    const double density = solid / size_of(s).prod();
    if (density >= opt.rho_max) {
      res.reached_target = true;
      measure(density);
      break;
    }
    if (opt.stress_max > 0 &&
        (s.love_weber[0] + s.love_weber[1] + s.love_weber[2]) / (3.0 * size_of(s).prod()) >= opt.stress_max) {
      res.reached_target = true;
      res.stop_reason = fmt::format("mean stress reached {:.4g} Pa at density {:.4f}", opt.stress_max, density);
      measure(density);
      break;
    }
    if (step >= opt.max_steps) {
      res.stop_reason = fmt::format("max_steps = {} reached at density {:.4f}", opt.max_steps, density);
      measure(density);
      break;
    }
    // 1. neighbours
    if (needs_rebuild(s)) build_neighbours(s);
    // 2. local solid fraction. Between tessellations each cell volume follows the motion to
    //    first order (first_order_volume: the box's stretch plus every particle's displacement
    //    u off the box's affine map), or with voronoi_predict off, scales with the box. A new
    //    tessellation is made when a particle moved off the affine field by more than
    //    voronoi_displacement R_min, or the box volume changed by voronoi_volume.
    if (reads_rho && have_contact) {
      bool refresh = s.tessellations == 0;
      const double volume = size_of(s).prod();
      const Eigen::Vector3d scale = size_of(s).cwiseQuotient(s.hi_tess - s.lo_tess);
      const double J = volume / s.volume_tess;
      double moved = 0.0;
      if (!refresh && (opt.voronoi_every == 0 || opt.voronoi_predict)) {
        // The periodic remap already carries x_tess along; walls scale the box about its
        // moving faces.
        s.u.resize(n);
        moved = std::sqrt(largest_of(s.threads, n, 0.0, [&](std::size_t i) {
          const Eigen::Vector3d affine =
              s.is_periodic ? s.x_tess[i] : Eigen::Vector3d(s.lo + (s.x_tess[i] - s.lo_tess).cwiseProduct(scale));
          s.u[i] = s.x[i] - affine;
          return s.u[i].squaredNorm();
        }));
      }
      if (opt.voronoi_every > 0) {
        refresh = refresh || step % opt.voronoi_every == 0;
      } else {
        refresh = refresh || moved > opt.voronoi_displacement * s.r_min ||
                  std::log(s.volume_tess / volume) > opt.voronoi_volume;
        // The law reads rho only through max(0, rho - rho0): no refresh while every cell is
        // certainly below rho0 (rho_upper_bound, to first order in the motion).
        if (refresh && opt.voronoi_skip_below_rho0 && s.tessellations > 0 && rho0 > 0) {
          const double upper = largest_of(s.threads, n, 0.0, [&](std::size_t i) {
            return rho_upper_bound(s.rho_tess[i], s.cells.volume[i], s.cells.surface[i], J, moved,
                                   s.r_max);
          });
          if (upper < rho0) {
            refresh = false;
            ++s.refreshes_skipped;
          }
        }
      }
      if (!refresh && opt.voronoi_predict) {
        // Updated when a particle moved a tenth of the refresh threshold since the last
        // update (the staleness is then small against the first-order error), scaled with
        // the box in between: the update reads every face (about 15 per particle); made every
        // step it added about a quarter to the run time of a 2000-sphere compaction.
        const double since = std::sqrt(largest_of(s.threads, n, 0.0, [&](std::size_t i) {
          return (s.u[i] - s.u_pred[i]).squaredNorm();
        }));
        if (since > 0.1 * opt.voronoi_displacement * s.r_min) {
          const Eigen::Vector3d e = scale - Eigen::Vector3d::Ones();
          // A cell predicted to lose half its affine volume: first order is no guide there.
          refresh = largest_of(s.threads, n, 0.0, [&](std::size_t i) {
                      const double v = first_order_volume(s.cells, i, e, s.u);
                      if (!(v > 0.5 * J * s.cells.volume[i])) return 1.0;
                      s.rho_pred[i] = s.rho_tess[i] * s.cells.volume[i] / v;
                      s.u_pred[i] = s.u[i];
                      return 0.0;
                    }) > 0.0;
          s.volume_pred = volume;
          ++s.predictions;
        }
      }
      // The last update (without voronoi_predict: the tessellation itself) scaled with the box.
      if (!refresh) {
        const double ratio = s.volume_pred / volume;
        for_chunks(s.threads, n, [&](int, std::size_t b, std::size_t e) {
          for (std::size_t i = b; i < e; ++i) s.rho_local[i] = s.rho_pred[i] * ratio;
        });
      }
      if (refresh) tessellate(s);
    }
    // 3. forces
    std::visit([&](const auto& p) { compute_forces(s, p, opt.viscous_damping, dt, step, opt.threads, force_sums); }, model);
    if (!have_contact)
      for (double k : s.stiffness)
        if (k > 0) have_contact = true;
    // 4. integrate, then move the boundary
    {
      const int chunks = chunk_count(s.threads, n);
      std::vector<double> damping(chunks, 0.0);
      std::vector<int> bad(chunks, -1);
      for_chunks(s.threads, n, [&](int t, std::size_t b, std::size_t e) {
        double work = 0.0;
        for (std::size_t i = b; i < e; ++i) {
          for (int a = 0; a < 3; ++a) {
            const double f = s.f[i][a];
            double damp = 0.0;
            if (opt.local_damping > 0 && s.v[i][a] != 0.0)
              damp = opt.local_damping * std::abs(f) * (s.v[i][a] > 0 ? 1.0 : -1.0);
            const double v_old = s.v[i][a];
            s.v[i][a] += (f - damp) / s.m[i] * dt;
            work += damp * 0.5 * (v_old + s.v[i][a]) * dt;
          }
          s.x[i] += s.v[i] * dt;
          if (bad[t] < 0 && !s.x[i].allFinite()) bad[t] = static_cast<int>(i);
        }
        damping[t] = work;
      });
      for (int t = 0; t < chunks; ++t) {
        if (bad[t] >= 0)
          throw SimulationError(fmt::format("step {}: particle {} has a non-finite position (dt {:.3g} s, "
                                            "stiffness {:.3g} N/m)",
                                            step, s.original[bad[t]], dt, s.stiffness[bad[t]]));
        s.damping_work += damping[t];
      }
    }
    // Strain of each axis this step: fixed, or (servo) shared out so that each axis's stress
    // moves towards the mean: an axis carrying more than the mean strains less. The mean
    // strain per step is kept, so the density path is that of the strain-controlled run.
    std::array<double, 3> axis_strain{};
    for (int a = 0; a < 3; ++a) axis_strain[a] = loaded[a] ? opt.strain_per_step : 0.0;
    if (opt.servo && opt.loading == Loading::isostatic) {
      const Eigen::Vector3d Ls = size_of(s);
      std::array<double, 3> sigma{};
      for (int a = 0; a < 3; ++a)
        sigma[a] = s.is_periodic ? s.love_weber[a] / Ls.prod()
                                 : 0.5 * (s.wall_force[2 * a] + s.wall_force[2 * a + 1]) / (Ls.prod() / Ls[a]);
      const double mean = (sigma[0] + sigma[1] + sigma[2]) / 3.0;
      if (mean > 0) {
        std::array<double, 3> w{};
        for (int a = 0; a < 3; ++a)
          w[a] = std::clamp(1.0 + opt.servo_gain * (mean - sigma[a]) / mean, 0.0, 2.0);
        const double sum = w[0] + w[1] + w[2];
        for (int a = 0; a < 3; ++a) axis_strain[a] = opt.strain_per_step * 3.0 * w[a] / sum;
      }
    }
    for (int a = 0; a < 3; ++a) {
      if (!loaded[a]) continue;
      const double lambda = std::exp(-axis_strain[a]);
      const double L = s.hi[a] - s.lo[a];
      if (s.is_periodic) {
        const double lo = s.lo[a];
        for_chunks(s.threads, n, [&](int, std::size_t b, std::size_t e) {
          for (std::size_t i = b; i < e; ++i) {
            s.x[i][a] = lo + (s.x[i][a] - lo) * lambda;
            s.x_build[i][a] = lo + (s.x_build[i][a] - lo) * lambda;
            s.x_tess[i][a] = lo + (s.x_tess[i][a] - lo) * lambda;
          }
        });
        s.hi[a] = s.lo[a] + L * lambda;
        // Work of the boundary: stress x volume change.
        wall_work += s.love_weber[a] * (1.0 - lambda);
      } else {
        const double move = 0.5 * L * (1.0 - lambda);
        s.lo[a] += move;
        s.hi[a] -= move;
        wall_work += (s.wall_force[2 * a] + s.wall_force[2 * a + 1]) * move;
      }
    }
    s.strain += *std::max_element(axis_strain.begin(), axis_strain.end());  // bounds wall motion
    time += dt;
    ++step;
    // 5. adapt the step
    if (opt.fixed_dt <= 0) {
      // min over i of m_i / K_i, then one square root
      const double inf = std::numeric_limits<double>::infinity();
      const double ratio = largest_of(
          s.threads, n, inf,
          [&](std::size_t i) { return s.stiffness[i] > 0 ? s.m[i] / s.stiffness[i] : inf; },
          /*smallest=*/true);
      const double target = std::isfinite(ratio) ? std::min(dt_ceiling, opt.dt_safety * std::sqrt(ratio)) : dt_ceiling;
      dt = std::min(target, 1.1 * dt);
    }
    if (hooks.observer) {
      int active = 0;
      for (int i = 0; i < n; ++i) active += s.stiffness[i] > 0;
      if (!hooks.observer(step, time, in_input_order(s.x), in_input_order(s.v), active)) {
        res.stop_reason = "stopped by the observer";
        measure(solid / size_of(s).prod());
        break;
      }
    }
    // 6. measure
    const double d_now = solid / size_of(s).prod();
    if (d_now >= next_output + opt.output_drho) {
      measure(d_now);
      next_output = d_now;
    }
    if (opt.progress_seconds > 0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_progress).count() > opt.progress_seconds) {
        std::fprintf(stderr, "densa compact: step %ld, density %.4f of %.4f, dt %.3g s, %.0f s\n", step,
                     d_now, opt.rho_max, dt, std::chrono::duration<double>(now - t0).count());
        last_progress = now;
      }
    }
  }
  if (!opt.checkpoint.empty()) save_checkpoint();  // a stopped run continues from here
  res.steps = step;
  res.tessellations = s.tessellations;
  res.neighbour_builds = s.builds;
  res.voronoi_seconds = s.voronoi_seconds;
  res.refreshes_skipped = s.refreshes_skipped;
  res.rho_jump_max = s.rho_jump_max;
  res.predictions = s.predictions;
  res.rho_jump_rms = s.rho_jump_count > 0 ? std::sqrt(s.rho_jump_sum2 / double(s.rho_jump_count)) : 0.0;
  res.rho_jump_mean = s.rho_jump_count > 0 ? s.rho_jump_sum / double(s.rho_jump_count) : 0.0;
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace densa::dem
