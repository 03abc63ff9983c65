// The neighbour list between rebuilds: every pair that touches (and every wall a sphere reaches)
// is in the list at every step, checked against all pairs and images, while the periodic cell
// shrinks affinely, the particles move off the affine field, or the walls close in.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>

#include "dem/engine/neighbours.hpp"
#include "dem/engine/packer.hpp"

using namespace densa;
using namespace densa::engine;

namespace {

struct Scene {
  Particles p;
  Box box;
  NeighbourList nb;
  double strain = 0.0;
  std::vector<Eigen::Vector3d> none;  // no tessellation positions to carry
};

Scene scene(bool periodic, double polydispersity) {
  PackOptions po;
  po.count = 250;
  po.radius = 1e-3;
  po.polydispersity = polydispersity;
  po.density = 0.5;
  po.periodic = {periodic, periodic, periodic};
  po.seed = 4;
  const Packing packing = random_packing(po);
  Scene s;
  s.p.x = packing.centres;
  s.p.r = packing.radii;
  s.p.v.assign(s.p.x.size(), Eigen::Vector3d::Zero());
  s.p.r_min = *std::min_element(s.p.r.begin(), s.p.r.end());
  s.p.r_max = *std::max_element(s.p.r.begin(), s.p.r.end());
  s.box = {packing.lo, packing.hi, packing.periodic, periodic};
  s.nb.skin = 0.2 * s.p.r_min;  // the engine's default
  s.nb.build(s.p, s.box, 0.0, 1, s.none);
  return s;
}

bool listed(const NeighbourList& nb, int i, int j, const std::array<int, 3>& shift) {
  const Contact probe{i, j, shift, {}};
  const auto it = std::lower_bound(nb.contacts.begin(), nb.contacts.end(), probe);
  return it != nb.contacts.end() && it->same_pair(probe);
}

// Touching pairs and walls (by all pairs and the 27 images) missing from the list.
int missing(const Scene& s) {
  const auto& p = s.p;
  const Eigen::Vector3d L = s.box.size();
  int miss = 0;
  for (int i = 0; i < p.size(); ++i) {
    for (int j = i + 1; j < p.size(); ++j)
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c) {
            const std::array<int, 3> sh{a, b, c};
            if (!s.box.is_periodic && sh != std::array<int, 3>{0, 0, 0}) continue;
            const Eigen::Vector3d d = p.x[j] + Eigen::Vector3d(a * L[0], b * L[1], c * L[2]) - p.x[i];
            if (d.norm() < p.r[i] + p.r[j] && !listed(s.nb, i, j, sh)) ++miss;
          }
    if (!s.box.is_periodic)
      for (int a = 0; a < 3; ++a) {
        if (s.box.hi[a] - p.x[i][a] < p.r[i] && !listed(s.nb, i, -(2 * a + 2), {0, 0, 0})) ++miss;
        if (p.x[i][a] - s.box.lo[a] < p.r[i] && !listed(s.nb, i, -(2 * a + 1), {0, 0, 0})) ++miss;
      }
  }
  return miss;
}

// The periodic cell shrinks by `strain` a step on every axis, every position kept remapped as
// the engine does (the particles and the last build's), and each particle moves by `jitter`
// (uniform in each component, a fraction of R) off the affine field.
void shrink_cell(Scene& s, double strain, double jitter, std::mt19937& rng) {
  const double lambda = std::exp(-strain);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d lo = s.box.lo;
  for (int a = 0; a < 3; ++a) s.box.hi[a] = lo[a] + (s.box.hi[a] - lo[a]) * lambda;
  for (int i = 0; i < s.p.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      s.p.x[i][a] = lo[a] + (s.p.x[i][a] - lo[a]) * lambda + jitter * s.p.r_min * u(rng);
      s.nb.x_build[i][a] = lo[a] + (s.nb.x_build[i][a] - lo[a]) * lambda;
    }
  s.strain += strain;
}

}  // namespace

TEST_CASE("Between rebuilds the neighbour list holds every touching pair of a shrinking periodic cell",
          "[dem][neighbours]") {
  // Affine alone: the pairs just past the cutoff 2.2 R touch after a strain of ln 1.1 = 0.095,
  // which only the affine term of the rebuild test (strain x the pair's reach) catches in time.
  // With jitter: the non-affine motion too, monodisperse and polydisperse.
  struct Case {
    double polydispersity, strain, jitter;
    int steps;
  };
  for (const Case k : {Case{0.0, 2e-4, 0.0, 700}, Case{0.3, 2e-4, 0.0, 700}, Case{0.0, 1e-4, 0.01, 500},
                       Case{0.3, 1e-4, 0.01, 500}}) {
    INFO("polydispersity " << k.polydispersity << ", strain a step " << k.strain << ", jitter " << k.jitter);
    Scene s = scene(true, k.polydispersity);
    std::mt19937 rng(11);
    int worst = 0;
    for (int step = 0; step < k.steps; ++step) {
      shrink_cell(s, k.strain, k.jitter, rng);
      if (s.nb.needs_rebuild(s.p, s.box, s.strain, 1))
        s.nb.build(s.p, s.box, s.strain, 1, s.none);
      else if (step % 3 == 0)  // all pairs and images: every third step keeps the test short
        worst = std::max(worst, missing(s));
    }
    CHECK(worst == 0);
    // The test is not vacuous: the cell's strain passed what the skin covers, and the list was
    // rebuilt, but not every step.
    CHECK(s.nb.builds > 1);
    CHECK(s.nb.builds < k.steps / 10);
  }
}

TEST_CASE("Between rebuilds the neighbour list holds every wall a sphere reaches as the walls close in",
          "[dem][neighbours]") {
  // The walls move by strain x L (half of it each side) while the particles stay: the rebuild
  // test bounds that by the box, not by a pair's reach.
  Scene s = scene(false, 0.2);
  for (int step = 0; step < 400; ++step) {
    const double strain = 1e-4;
    for (int a = 0; a < 3; ++a) {
      const double move = 0.5 * (s.box.hi[a] - s.box.lo[a]) * (1.0 - std::exp(-strain));
      s.box.lo[a] += move;
      s.box.hi[a] -= move;
    }
    s.strain += strain;
    if (s.nb.needs_rebuild(s.p, s.box, s.strain, 1))
      s.nb.build(s.p, s.box, s.strain, 1, s.none);
    else
      REQUIRE(missing(s) == 0);
  }
  CHECK(s.nb.builds > 2);
}

namespace {

using Key = std::tuple<int, int, int, int, int>;  // i, j, shift

// Every pair (i <= j, each image, a particle's own images from the positive shift) within
// r_i + r_j + skin, by all pairs and the 27 images: what a build must list.
std::vector<Key> pairs_within_cutoff(const Scene& s) {
  const auto& p = s.p;
  const Eigen::Vector3d L = s.box.size();
  const int layers = s.box.is_periodic ? 1 : 0;
  std::vector<Key> out;
  for (int i = 0; i < p.size(); ++i)
    for (int j = i; j < p.size(); ++j)
      for (int a = -layers; a <= layers; ++a)
        for (int b = -layers; b <= layers; ++b)
          for (int c = -layers; c <= layers; ++c) {
            if (i == j && std::make_tuple(a, b, c) <= std::make_tuple(0, 0, 0)) continue;
            const Eigen::Vector3d d = p.x[j] + Eigen::Vector3d(a * L[0], b * L[1], c * L[2]) - p.x[i];
            if (d.norm() < p.r[i] + p.r[j] + s.nb.skin) out.emplace_back(i, j, a, b, c);
          }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Key> listed_pairs(const NeighbourList& nb) {
  std::vector<Key> out;
  for (const auto& c : nb.contacts)
    if (c.j >= 0) out.emplace_back(c.i, c.j, c.shift[0], c.shift[1], c.shift[2]);
  return out;
}

}  // namespace

TEST_CASE("A build lists every pair within the cutoff and no other, the same on 1, 2 and 3 threads",
          "[neighbours]") {
  for (const bool periodic : {true, false}) {
    Scene s = scene(periodic, 0.2);
    const auto expected = pairs_within_cutoff(s);
    REQUIRE(expected.size() > 500);  // the scene has pairs to find
    for (const int threads : {1, 2, 3}) {
      NeighbourList nb;
      nb.skin = s.nb.skin;
      nb.build(s.p, s.box, 0.0, threads, s.none);
      INFO("periodic " << periodic << ", threads " << threads);
      CHECK(listed_pairs(nb) == expected);
      CHECK(std::is_sorted(nb.contacts.begin(), nb.contacts.end()));
      // A second build into the first's buffers gives the same list again.
      nb.build(s.p, s.box, 0.0, threads, s.none);
      CHECK(listed_pairs(nb) == expected);
    }
  }
}

TEST_CASE("A rebuild carries each staying pair's state and spring, across the periodic wrap too",
          "[neighbours]") {
  Scene s = scene(true, 0.2);
  s.nb.track_states = s.nb.track_springs = true;
  s.nb.build(s.p, s.box, 0.0, 2, s.none);
  REQUIRE(s.nb.states.size() == s.nb.contacts.size());
  REQUIRE(s.nb.springs.size() == s.nb.contacts.size());
  // Each pair marked by its particles (no pair meets two images of a partner in this box).
  auto mark = [](int i, int j) { return 1000.0 * i + j + 1.0; };
  std::vector<std::pair<int, int>> before;
  for (std::size_t k = 0; k < s.nb.contacts.size(); ++k) {
    const auto& c = s.nb.contacts[k];
    s.nb.states[k][0] = mark(c.i, c.j);
    s.nb.springs[k] = {mark(c.i, c.j), 0.0, -mark(c.i, c.j)};
    before.emplace_back(c.i, c.j);
  }
  // Every sphere moved by most of a radius along each axis: the geometry of every pair is
  // kept, and the spheres near the upper faces wrap to the lower ones at the rebuild (new image
  // shifts on every axis).
  const Eigen::Vector3d move = Eigen::Vector3d(0.9, 0.8, 0.7) * s.p.r_min;
  std::array<int, 3> near_face{};
  for (auto& x : s.p.x) {
    for (int a = 0; a < 3; ++a) near_face[a] += x[a] + move[a] >= s.box.hi[a];
    x += move;
  }
  for (int a = 0; a < 3; ++a) REQUIRE(near_face[a] > 5);
  s.nb.build(s.p, s.box, 0.0, 2, s.none);
  std::sort(before.begin(), before.end());
  int carried = 0, fresh = 0;
  for (std::size_t k = 0; k < s.nb.contacts.size(); ++k) {
    const auto& c = s.nb.contacts[k];
    const bool stayed = std::binary_search(before.begin(), before.end(), std::make_pair(c.i, c.j));
    if (stayed) {
      ++carried;
      CHECK(s.nb.states[k][0] == mark(c.i, c.j));
      CHECK(s.nb.springs[k][0] == mark(c.i, c.j));
      CHECK(s.nb.springs[k][2] == -mark(c.i, c.j));
    } else {
      ++fresh;
      CHECK(s.nb.states[k][0] == 0.0);
      CHECK(s.nb.springs[k][0] == 0.0);
    }
  }
  // A rigid translation keeps every pair: all carried, none new.
  CHECK(carried == static_cast<int>(before.size()));
  CHECK(fresh == 0);
}

TEST_CASE("A pair that leaves the list keeps its law state until it returns, across the periodic wrap too",
          "[neighbours]") {
  Scene s = scene(true, 0.2);
  s.nb.track_states = s.nb.track_springs = true;
  s.nb.build(s.p, s.box, 0.0, 2, s.none);
  auto mark = [](int i, int j) { return 1000.0 * i + j + 1.0; };
  std::vector<std::pair<int, int>> before;
  for (std::size_t k = 0; k < s.nb.contacts.size(); ++k) {
    const auto& c = s.nb.contacts[k];
    if (c.j < 0) continue;
    s.nb.states[k][0] = mark(c.i, c.j);
    s.nb.springs[k] = {1.0, 2.0, 3.0};
    before.emplace_back(c.i, c.j);
  }
  std::sort(before.begin(), before.end());
  // Every sphere moved by a radius in a random direction, the list rebuilt (most pairs leave,
  // and the spheres near the faces wrap), then moved back and the list rebuilt again.
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> move(s.p.x.size());
  for (auto& m : move) {
    m = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    m *= s.p.r_min / m.norm();
  }
  for (std::size_t i = 0; i < move.size(); ++i) s.p.x[i] += move[i];
  s.nb.build(s.p, s.box, 0.0, 2, s.none);
  std::vector<std::pair<int, int>> stayed;
  for (const auto& c : s.nb.contacts)
    if (std::binary_search(before.begin(), before.end(), std::make_pair(c.i, c.j))) stayed.emplace_back(c.i, c.j);
  const std::size_t left = before.size() - stayed.size();
  REQUIRE(left > before.size() / 4);
  CHECK(s.nb.retired.size() == left);  // every pair that left had a state
  // Moved back: a sphere that wrapped is now a box edge outside the box, and wraps again.
  for (std::size_t i = 0; i < move.size(); ++i) s.p.x[i] -= move[i];
  int wrapped_back = 0;
  for (auto& x : s.p.x)
    for (int a = 0; a < 3; ++a)
      wrapped_back += x[a] < s.box.lo[a] || x[a] >= s.box.hi[a];
  REQUIRE(wrapped_back > 5);  // the next build wraps these (their retired shifts must follow)
  s.nb.build(s.p, s.box, 0.0, 2, s.none);
  int back = 0, fresh = 0;
  for (std::size_t k = 0; k < s.nb.contacts.size(); ++k) {
    const auto& c = s.nb.contacts[k];
    if (c.j < 0) continue;
    if (std::binary_search(before.begin(), before.end(), std::make_pair(c.i, c.j))) {
      ++back;
      CHECK(s.nb.states[k][0] == mark(c.i, c.j));
      // A spring does not outlive a separation (an open contact loses it): only the pairs
      // that stayed in the list have theirs.
      const bool stay = std::find(stayed.begin(), stayed.end(), std::make_pair(c.i, c.j)) != stayed.end();
      CHECK(s.nb.springs[k][0] == (stay ? 1.0 : 0.0));
    } else {
      ++fresh;
      CHECK(s.nb.states[k][0] == 0.0);
    }
  }
  CHECK(back == static_cast<int>(before.size()));  // the geometry is back: every pair too
  CHECK(fresh == 0);
  CHECK(s.nb.retired.empty());
  CHECK(s.nb.states_returned == static_cast<long>(left));
}
