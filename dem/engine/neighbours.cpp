#include "dem/engine/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>

#include "dem/common/parallel.hpp"

namespace densa::engine {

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
void NeighbourList::build(Particles& p, const Box& box, double strain, int threads,
                          std::vector<Eigen::Vector3d>& carried) {
  std::vector<Contact> fresh;
  const Eigen::Vector3d L = box.size();
  const int n = static_cast<int>(p.x.size());
  // Wrap periodic positions into the box (the grid needs it), and keep the contacts' image
  // shifts consistent so their history survives: x_i + w_i L changes shift s to s + w_i - w_j.
  if (box.is_periodic) {
    const PeriodicCell cell = box.cell();
    std::vector<std::array<int, 3>> w(n, {0, 0, 0});
    bool any = false;
    for (int i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) {
        const int k = cell.image_shift(p.x[i][a], a);
        if (k != 0) {
          w[i][a] = k;
          p.x[i][a] += k * L[a];
          if (!carried.empty()) carried[i][a] += k * L[a];
          any = true;
        }
      }
    if (any) {
      for (auto& c : contacts)
        if (c.j >= 0)
          for (int a = 0; a < 3; ++a) c.shift[a] += w[c.i][a] - w[c.j][a];
      std::sort(contacts.begin(), contacts.end());
    }
  }
  const double reach = 2 * p.r_max + skin;
  std::array<int, 3> layers{0, 0, 0};
  for (int a = 0; a < 3; ++a)
    if (box.periodic[a]) layers[a] = static_cast<int>(std::ceil(reach / L[a]));
  // Uniform grid of cells at least `reach` wide; small systems or cells fall back to all pairs.
  std::array<int, 3> nc;
  for (int a = 0; a < 3; ++a) nc[a] = std::max(1, static_cast<int>(L[a] / reach));
  const bool grid = n > 64 && nc[0] >= 3 && nc[1] >= 3 && nc[2] >= 3;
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
    auto cell_index = [&](const Eigen::Vector3d& x, int a) {
      return std::clamp(static_cast<int>((x[a] - box.lo[a]) / L[a] * nc[a]), 0, nc[a] - 1);
    };
    std::vector<int> cell(n), start(cells + 1, 0), order(n);
    for (int i = 0; i < n; ++i) {
      cell[i] = (cell_index(p.x[i], 0) * nc[1] + cell_index(p.x[i], 1)) * nc[2] + cell_index(p.x[i], 2);
      ++start[cell[i] + 1];
    }
    for (int c = 0; c < cells; ++c) start[c + 1] += start[c];
    {
      std::vector<int> fill(start.begin(), start.end() - 1);
      for (int i = 0; i < n; ++i) order[fill[cell[i]]++] = i;
    }
    std::vector<std::vector<Contact>> part(chunk_count(threads, n));
    for_chunks(threads, n, [&](int t, std::size_t b, std::size_t e) {
      auto& out = part[t];
      for (int i = static_cast<int>(b); i < static_cast<int>(e); ++i) {
        // The list comes out sorted (by i, then j and shift) without a global sort: the
        // chunks run over i in order, each particle's walls come first (j < 0), and its few
        // pairs are sorted here, on the chunk's thread.
        try_walls(i, out);
        const std::size_t first_pair = out.size();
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
              const int qc = (q[0] * nc[1] + q[1]) * nc[2] + q[2];
              for (int k = start[qc]; k < start[qc + 1]; ++k)
                if (order[k] >= i) try_pair(i, order[k], sh, out);
            }
        std::sort(out.begin() + static_cast<std::ptrdiff_t>(first_pair), out.end());
      }
    });
    // One chunk's list becomes the list (no second copy of every contact at the rebuild's
    // peak); more are joined in chunk order, each freed once copied.
    if (part.size() == 1) {
      fresh = std::move(part[0]);
    } else {
      std::size_t total = 0;
      for (const auto& pc : part) total += pc.size();
      fresh.reserve(total);
      for (auto& pc : part) {
        fresh.insert(fresh.end(), pc.begin(), pc.end());
        std::vector<Contact>().swap(pc);
      }
    }
  }
  if (!grid) {
    for (int i = 0; i < n; ++i) try_walls(i, fresh);
    std::sort(fresh.begin(), fresh.end());
  }
  // Carry the history (and the springs) of pairs that stay (both lists are sorted).
  std::vector<Spring> fresh_springs(track_springs ? fresh.size() : 0, Spring{});
  std::size_t k = 0;
  for (std::size_t m = 0; m < fresh.size(); ++m) {
    auto& c = fresh[m];
    while (k < contacts.size() && contacts[k] < c) ++k;
    if (k < contacts.size() && contacts[k].same_pair(c)) {
      c.history = contacts[k].history;
      if (track_springs && k < springs.size()) fresh_springs[m] = springs[k];
    }
  }
  contacts = std::move(fresh);
  springs = std::move(fresh_springs);
  x_build = p.x;
  r_build = p.r;
  reach_build = 2 * (r_build.empty() ? 0.0 : *std::max_element(r_build.begin(), r_build.end())) + skin;
  radius_growth = 0.0;
  strain_build = strain;
  ++builds;
}

bool NeighbourList::needs_rebuild(const Particles& p, const Box& box, double strain,
                                  int threads) const {
  const double worst = std::sqrt(largest_of(threads, p.x.size(), 0.0, [&](std::size_t i) {
    return (p.x[i] - x_build[i]).squaredNorm();
  }));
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
