#include "dem/engine/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <cstdint>
#include <tuple>

#include "dem/common/parallel.hpp"

namespace densa::engine {

namespace {

// An array of n for the new build, in the last build's buffer (its pages warm), its elements
// the old ones until the join zeroes them, chunk by chunk on the chunks' threads.
template <class T>
std::vector<T> from_spare(std::vector<T>& spare, std::size_t n) {
  std::vector<T> v;
  v.swap(spare);
  v.resize(n);
  return v;
}

// The new array becomes the live one; the old one the next build's buffer.
template <class T>
void keep_new(std::vector<T>& live, std::vector<T>& fresh, std::vector<T>& spare) {
  live.swap(fresh);
  spare = std::move(fresh);
}

}  // namespace

// Particles in layers R_max / 2 thick across the box's longest axis, each layer in Morton
// order of a grid of cells 2 R_max wide over the other two axes: a contact's partner sits in
// the same layer or one of the next few, so the force pass sweeps the box once and reads
// positions from cache (input order is arbitrary, e.g. a packer's), and a thread's share of the
// particles is a slab whose boundary rows are contiguous. Against a 3-D Morton order of the
// same cells: one thread 1 % (4000 spheres) and 10 % (1e5) faster, two threads 5-9 %
// (bench/README.md).
std::vector<int> spatial_order(const Packing& p) {
  const Eigen::Vector3d L = p.hi - p.lo;
  const double width = 2 * *std::max_element(p.radii.begin(), p.radii.end());
  int across = 2;  // the layers' normal: the longest axis (z of a cube)
  for (int a = 1; a >= 0; --a)
    if (L[a] > L[across]) across = a;
  auto spread = [](std::uint64_t v) {  // 21 bits -> every second bit
    v &= 0x1fffff;
    v = (v | v << 16) & 0x0000ffff0000ffffULL;
    v = (v | v << 8) & 0x00ff00ff00ff00ffULL;
    v = (v | v << 4) & 0x0f0f0f0f0f0f0f0fULL;
    v = (v | v << 2) & 0x3333333333333333ULL;
    v = (v | v << 1) & 0x5555555555555555ULL;
    return v;
  };
  auto cell = [&](std::size_t i, int a, double w) {
    return static_cast<std::uint64_t>(std::clamp((p.centres[i][a] - p.lo[a]) / w, 0.0, std::min(L[a] / w, 2e6)));
  };
  std::vector<std::pair<std::uint64_t, int>> key(p.centres.size());
  for (std::size_t i = 0; i < p.centres.size(); ++i) {
    std::uint64_t code = cell(i, across, width / 4) << 42;
    for (int a = 0, bit = 0; a < 3; ++a)
      if (a != across) code |= spread(cell(i, a, width)) << bit++;
    key[i] = {code, static_cast<int>(i)};
  }
  std::sort(key.begin(), key.end());
  std::vector<int> order(key.size());
  for (std::size_t k = 0; k < key.size(); ++k) order[k] = key[k].second;
  return order;
}

// The history (states, springs) of the new contacts [begin, end) that the last build had (both
// lists are sorted; the old list is searched from the first of them, so ranges can go apart).
// With states, `kept` flags the old contacts found, and a new pair the old list lacks takes
// its state from `retired` if it left before (`returned` flags the entry): every flag is one
// contact's or one entry's, so ranges on other threads write other bytes.
void NeighbourList::carry_history(std::vector<Contact>& fresh, std::vector<Spring>& fresh_springs,
                                  std::vector<laws::StateSlot>& fresh_states, std::size_t begin,
                                  std::size_t end, std::vector<char>& kept, std::vector<char>& returned) const {
  if (begin == end) return;
  const auto first = std::lower_bound(contacts.begin(), contacts.end(), fresh[begin]);
  auto k = static_cast<std::size_t>(first - contacts.begin());
  const bool states_kept = track_states && states.size() == contacts.size();
  for (std::size_t m = begin; m < end; ++m) {
    auto& c = fresh[m];
    while (k < contacts.size() && contacts[k] < c) ++k;
    if (k < contacts.size() && contacts[k].same_pair(c)) {
      c.history = contacts[k].history;
      if (track_springs && k < springs.size()) fresh_springs[m] = springs[k];
      if (states_kept) {
        fresh_states[m] = states[k];
        kept[k] = 1;
      }
    } else if (track_states && !retired.empty()) {
      const auto r = std::lower_bound(retired.begin(), retired.end(), c,
                                      [](const Retired& e, const Contact& x) { return e < x; });
      if (r != retired.end() && r->same_pair(c)) {
        fresh_states[m] = r->state;
        returned[static_cast<std::size_t>(r - retired.begin())] = 1;
      }
    }
  }
}

// After the carry: the entries that came back leave `retired`, and the old contacts that
// were not kept and had a state (a zeroed slot never touched) join it, in order.
void NeighbourList::retire_states(const std::vector<char>& kept, const std::vector<char>& returned) {
  std::vector<Retired> leaving;
  if (states.size() == contacts.size())
    for (std::size_t k = 0; k < contacts.size(); ++k)
      if (!kept[k] && states[k] != laws::StateSlot{}) {
        const Contact& c = contacts[k];
        leaving.push_back({c.i, c.j, c.shift, states[k]});
      }
  std::vector<Retired> stay;
  for (std::size_t e = 0; e < retired.size(); ++e)
    if (!returned[e]) stay.push_back(retired[e]);
  states_returned += static_cast<long>(retired.size() - stay.size());
  // Both sorted, and no pair in both (a retired pair was not in the old list).
  retired.clear();
  std::merge(stay.begin(), stay.end(), leaving.begin(), leaving.end(), std::back_inserter(retired));
}

// Candidate contacts within r_i + r_j + skin, and walls within r + skin; history carried over.
void NeighbourList::build(Particles& p, const Box& box, double strain, int threads,
                          std::vector<Eigen::Vector3d>& carried) {
  // The new list is written into the last build's (its pages warm: writing a fresh allocation
  // of the list was a third of the search's time, in page faults and write misses). Its
  // elements are kept until overwritten: growing it to the joined size then constructs only
  // what the list grew by, not every contact on one thread (7 % of a two-thread build at 4000).
  std::vector<Contact> fresh;
  fresh.swap(spare_contacts_);
  const Eigen::Vector3d L = box.size();
  const int n = static_cast<int>(p.x.size());
  const double reach = 2 * p.r_max + skin;
  std::array<int, 3> layers{0, 0, 0};
  for (int a = 0; a < 3; ++a)
    if (box.periodic[a]) layers[a] = static_cast<int>(std::ceil(reach / L[a]));
  // Uniform grid of cells at least `reach` wide; small systems or cells fall back to all pairs.
  std::array<int, 3> nc;
  for (int a = 0; a < 3; ++a) nc[a] = std::max(1, static_cast<int>(L[a] / reach));
  const bool grid = n > 64 && nc[0] >= 3 && nc[1] >= 3 && nc[2] >= 3;
  const int cells = grid ? nc[0] * nc[1] * nc[2] : 0;
  // The search's chunks, in one contiguous group of particles a thread (for_chunk_groups:
  // close to the integration's shares), so that each thread wraps, files and searches mostly
  // the particles it moved.
  parts_.resize(threads > 1 ? threads * std::clamp(n / (256 * threads), 1, 8) : 1);
  const int chunks = static_cast<int>(parts_.size()), groups = chunk_groups(threads, chunks);
  // Wrap periodic positions into the box (the grid needs it), and keep the contacts' image
  // shifts consistent so their history survives: x_i + w_i L changes shift s to s + w_i - w_j.
  // Each particle's grid cell, counted per group, for the counting sort below.
  const PeriodicCell pcell = box.cell();
  auto& w = scratch_.wrap;
  auto& cell = scratch_.cell;
  auto& filled = scratch_.counts;
  w.resize(box.is_periodic ? n : 0);
  cell.resize(grid ? n : 0);
  filled.resize(groups);
  std::vector<char> wrapped(groups, 0);
  auto cell_index = [&](const Eigen::Vector3d& x, int a) {
    return std::clamp(static_cast<int>((x[a] - box.lo[a]) / L[a] * nc[a]), 0, nc[a] - 1);
  };
  for_chunk_group_spans(threads, static_cast<std::size_t>(n), chunks, [&](int g, std::size_t b, std::size_t e) {
    filled[g].assign(cells, 0);  // zeroed on the thread that counts
    for (auto i = static_cast<int>(b); i < static_cast<int>(e); ++i) {
      if (box.is_periodic)
        for (int a = 0; a < 3; ++a) {
          const int k = pcell.image_shift(p.x[i][a], a);
          w[i][a] = k;
          if (k != 0) {
            p.x[i][a] += k * L[a];
            if (!carried.empty()) carried[i][a] += k * L[a];
            wrapped[g] = 1;
          }
        }
      if (grid) {
        cell[i] = (cell_index(p.x[i], 0) * nc[1] + cell_index(p.x[i], 1)) * nc[2] + cell_index(p.x[i], 2);
        ++filled[g][cell[i]];
      }
    }
  });
  if (std::find(wrapped.begin(), wrapped.end(), 1) != wrapped.end()) {
    auto follow = [&](auto& list) {  // the contacts' or the retired states' image shifts
      for_static_chunks(groups, list.size(), [&](int, std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k) {
          auto& c = list[k];
          if (c.j >= 0)
            for (int a = 0; a < 3; ++a) c.shift[a] += w[c.i][a] - w[c.j][a];
        }
      });
    };
    follow(contacts);
    follow(retired);
    // The list stays sorted: every contact of a pair (i, j) gets the same w_i - w_j, and
    // adding one vector to shifts keeps their lexicographic order (no sort, and the states
    // and springs stay beside their contacts).
  }
  // A pair (j >= i) with j's image shift sh, once: a particle meets each of its own images
  // once, from the lexicographically positive shift.
  auto try_pair = [&](int i, int j, const std::array<int, 3>& sh, std::vector<Contact>& out) {
    if (i == j && std::make_tuple(sh[0], sh[1], sh[2]) <= std::make_tuple(0, 0, 0)) return;
    const Eigen::Vector3d d = p.x[j] + Eigen::Vector3d(sh[0] * L[0], sh[1] * L[1], sh[2] * L[2]) - p.x[i];
    if (d.norm() < p.r[i] + p.r[j] + skin) out.push_back({i, j, sh, {}});
  };
  // The walls within reach of particle i, in the contacts' order (j = -6 .. -1).
  auto try_walls = [&](int i, std::vector<Contact>& out) {
    for (int a = 2; a >= 0; --a) {
      if (box.periodic[a]) continue;
      if (box.hi[a] - p.x[i][a] < p.r[i] + skin) out.push_back({i, -(2 * a + 2), {0, 0, 0}, {}});
      if (p.x[i][a] - box.lo[a] < p.r[i] + skin) out.push_back({i, -(2 * a + 1), {0, 0, 0}, {}});
    }
  };
  // Where each chunk's contacts start in the joined list (the last entry: its size).
  std::vector<std::size_t> at{0, 0};
  if (!grid) {
    fresh.clear();
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j)
        for (int a = -layers[0]; a <= layers[0]; ++a)
          for (int b = -layers[1]; b <= layers[1]; ++b)
            for (int c = -layers[2]; c <= layers[2]; ++c) try_pair(i, j, {a, b, c}, fresh);
    for (int i = 0; i < n; ++i) try_walls(i, fresh);
    std::sort(fresh.begin(), fresh.end());
    at[1] = fresh.size();
  } else {
    // Cells as one array sorted by cell (the counting sort above); the candidate search runs
    // in chunks of particles, each into its own list, joined in chunk order. The centres and
    // radii in the grid's order: the sweep reads each cell's particles in a run, not
    // scattered; the cutoff is the same sum as before, (r_i + r_j) + skin.
    std::vector<int> start(cells + 1, 0);
    auto& order = scratch_.order;
    auto& xs = scratch_.xs;
    auto& rs = scratch_.rs;
    order.resize(n);
    xs.resize(n);
    rs.resize(n);
    for (int c = 0; c < cells; ++c) {
      start[c + 1] = start[c];
      for (int g = 0; g < groups; ++g) start[c + 1] += filled[g][c];
    }
    // Each group fills the places of a run of cells, its share of the sorted array, reading
    // every particle's cell in order (a cell's particles in the order one thread gives). The
    // particles of a cell lie anywhere in the particles' order: filled by particle, the
    // threads would write the same lines.
    for_static_chunks(groups, static_cast<std::size_t>(n), [&](int, std::size_t kb, std::size_t ke) {
      auto first_cell = [&](std::size_t k) {  // the first cell whose places start at k or after
        return static_cast<int>(std::lower_bound(start.begin(), start.end(), static_cast<int>(k)) - start.begin());
      };
      const int c0 = first_cell(kb), c1 = first_cell(ke);
      std::vector<int> fill(start.begin() + c0, start.begin() + c1);
      for (int i = 0; i < n; ++i) {
        const int c = cell[i];
        if (c < c0 || c >= c1) continue;
        const int k = fill[c - c0]++;
        order[k] = i, xs[k] = p.x[i], rs[k] = p.r[i];
      }
    });
    // One chunk writes into the list itself; more each into its own (kept between builds),
    // joined in chunk order; chunks of 256 particles or more, a multiple of the threads, in
    // one contiguous group a thread (the list does not depend on the split).
    const bool direct = parts_.size() == 1;
    if (direct) fresh.clear();
    for_chunk_groups(threads, n, static_cast<int>(parts_.size()), [&](int t, std::size_t b, std::size_t e) {
      auto& out = direct ? fresh : parts_[t];
      out.clear();
      // Particle i's pairs as keys j * 27 + image (the image's shift (s0, s1, s2), each in
      // -1..1 on a grid of at least 3 cells, as 9 (s0 + 1) + 3 (s1 + 1) + (s2 + 1)): their
      // order is the contacts' order (j, then shift), so eight-byte keys are sorted rather
      // than contacts. A candidate is written whether it is kept or not, the count moving by
      // the test (as fast as a branch per candidate in the runs measured, not slower).
      std::vector<std::int64_t> keys(64);
      for (int i = static_cast<int>(b); i < static_cast<int>(e); ++i) {
        // The list comes out sorted (by i, then j and shift) without a global sort: the
        // chunks run over i in order, each particle's walls come first (j < 0), and its few
        // pairs are sorted here, on the chunk's thread.
        try_walls(i, out);
        const Eigen::Vector3d xi = p.x[i];
        const double ri = p.r[i];
        const int c = cell[i];
        const int ci[3] = {c / (nc[1] * nc[2]), (c / nc[2]) % nc[1], c % nc[2]};
        std::size_t m = 0;
        // The candidates of cells [k0, k1) of the sorted array, at image shift sh.
        auto scan = [&](int k0, int k1, const std::array<int, 3>& sh) {
          // A particle meets each of its own images once, from the positive shift.
          const bool self_ok = std::make_tuple(sh[0], sh[1], sh[2]) > std::make_tuple(0, 0, 0);
          const int image = 9 * (sh[0] + 1) + 3 * (sh[1] + 1) + (sh[2] + 1);
          const Eigen::Vector3d shift_L(sh[0] * L[0], sh[1] * L[1], sh[2] * L[2]);
          if (m + static_cast<std::size_t>(k1 - k0) > keys.size()) keys.resize(2 * (m + static_cast<std::size_t>(k1 - k0)));
          for (int k = k0; k < k1; ++k) {
            const int j = order[k];
            // The same arithmetic as the pair's force: x_j + shift L - x_i (x + 0 is x).
            const Eigen::Vector3d d = Eigen::Vector3d(xs[k] + shift_L) - xi;
            // d.norm() < cut, decided by the squared distance except within a margin far
            // above rounding of the cut, where the root decides (rarely: a branch that
            // predicts).
            const double cut = ri + rs[k] + skin, d2 = d.squaredNorm(), c2 = cut * cut;
            bool keep = d2 < c2 * (1.0 - 1e-12);
            if (d2 >= c2 * (1.0 - 1e-12) && d2 <= c2 * (1.0 + 1e-12)) keep = std::sqrt(d2) < cut;
            keep = keep && (j > i || (j == i && self_ok));
            keys[m] = std::int64_t{j} * 27 + image;
            m += keep ? 1 : 0;
          }
        };
        // The 3 x 3 rows of cells along z around i's: the cells of a row are consecutive in
        // the sorted array, so the three of a row without a wrap are one run (two with one).
        for (int da = -1; da <= 1; ++da)
          for (int db = -1; db <= 1; ++db) {
            int q[2] = {ci[0] + da, ci[1] + db};
            std::array<int, 3> sh{0, 0, 0};
            bool skip = false;
            for (int a = 0; a < 2; ++a) {
              if (q[a] < 0) {
                if (!box.periodic[a]) skip = true;
                q[a] += nc[a];
                sh[a] = -1;
              } else if (q[a] >= nc[a]) {
                if (!box.periodic[a]) skip = true;
                q[a] -= nc[a];
                sh[a] = 1;
              }
            }
            if (skip) continue;
            const int row = (q[0] * nc[1] + q[1]) * nc[2];
            const int z = ci[2], nz = nc[2];
            // The row's cells z - 1 .. z + 1 unwrapped, then the one across the box's face.
            scan(start[row + std::max(z - 1, 0)], start[row + std::min(z + 2, nz)], sh);
            if (box.periodic[2] && z == 0) scan(start[row + nz - 1], start[row + nz], {sh[0], sh[1], -1});
            if (box.periodic[2] && z == nz - 1) scan(start[row], start[row + 1], {sh[0], sh[1], 1});
          }
        std::sort(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(m));
        for (std::size_t k = 0; k < m; ++k) {
          const int j = static_cast<int>(keys[k] / 27), image = static_cast<int>(keys[k] % 27);
          out.push_back({i, j, {image / 9 - 1, (image / 3) % 3 - 1, image % 3 - 1}, {}});
        }
      }
    });
    at.assign(parts_.size() + 1, 0);
    for (std::size_t t = 0; t < parts_.size(); ++t) at[t + 1] = at[t] + (direct ? fresh.size() : parts_[t].size());
    if (!direct) fresh.resize(at.back());
  }
  // The chunks joined in order, each copied to its place and its history carried on the
  // chunk's thread (one thread doing both took an eighth of a two-thread build).
  std::vector<Spring> fresh_springs = from_spare(spare_springs_, track_springs ? fresh.size() : 0);
  std::vector<laws::StateSlot> fresh_states = from_spare(spare_states_, track_states ? fresh.size() : 0);
  const int joins = static_cast<int>(at.size()) - 1;
  const bool joined = joins > 1;
  std::vector<char> kept(track_states ? contacts.size() : 0, 0), returned(track_states ? retired.size() : 0, 0);
  x_build.resize(n);  // the positions and radii of this build, each copied by its chunk
  r_build.resize(n);
  for_chunk_groups(threads, static_cast<std::size_t>(n), joins, [&](int t, std::size_t pb, std::size_t pe) {
    std::copy(p.x.begin() + static_cast<std::ptrdiff_t>(pb), p.x.begin() + static_cast<std::ptrdiff_t>(pe),
              x_build.begin() + static_cast<std::ptrdiff_t>(pb));
    std::copy(p.r.begin() + static_cast<std::ptrdiff_t>(pb), p.r.begin() + static_cast<std::ptrdiff_t>(pe),
              r_build.begin() + static_cast<std::ptrdiff_t>(pb));
    if (joined)
      std::copy(parts_[t].begin(), parts_[t].end(), fresh.begin() + static_cast<std::ptrdiff_t>(at[t]));
    const auto b = static_cast<std::ptrdiff_t>(at[t]), e = static_cast<std::ptrdiff_t>(at[t + 1]);
    if (track_springs) std::fill(fresh_springs.begin() + b, fresh_springs.begin() + e, Spring{});
    if (track_states) std::fill(fresh_states.begin() + b, fresh_states.begin() + e, laws::StateSlot{});
    carry_history(fresh, fresh_springs, fresh_states, at[t], at[t + 1], kept, returned);
  });
  if (track_states) retire_states(kept, returned);
  // The old list, springs and states are the next build's buffers.
  keep_new(contacts, fresh, spare_contacts_);
  keep_new(springs, fresh_springs, spare_springs_);
  keep_new(states, fresh_states, spare_states_);
  reach_build = 2 * (r_build.empty() ? 0.0 : *std::max_element(r_build.begin(), r_build.end())) + skin;
  radius_growth = 0.0;
  strain_build = strain;
  ++builds;
}

double NeighbourList::largest_move_sq(const Particles& p, int threads) const {
  return largest_of(threads, p.x.size(), 0.0, [&](std::size_t i) { return move_sq(p, i); });
}

bool NeighbourList::needs_rebuild(double largest_move_sq, const Box& box, double strain) const {
  const double worst = std::sqrt(largest_move_sq);
  // Walls moved by (strain since the build) x (box size) at most. A periodic cell instead
  // remaps every position (and x_build) affinely, so p.x - x_build is the non-affine motion
  // alone, and the affine part brings a pair at the cutoff c = r_i + r_j + skin of the build
  // closer by (1 - lambda) c <= (strain since the build) x c (farther pairs keep their margin):
  // the bound is the pair's reach, not the box's (220 -> 182 rebuilds in scene A of
  // bench/side-by-side: the particles' own motion sets the rest).
  const bool all_periodic = box.periodic[0] && box.periodic[1] && box.periodic[2];
  const double boundary = (strain - strain_build) * (all_periodic ? reach_build : box.size().maxCoeff());
  return 2 * worst + boundary + 2 * radius_growth > skin;
}

}  // namespace densa::engine
