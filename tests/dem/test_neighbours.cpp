// The neighbour list between rebuilds: every pair that touches (and every wall a sphere reaches)
// is in the list at every step, checked against all pairs and images, while the periodic cell
// shrinks affinely, the particles move off the affine field, or the walls close in.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <random>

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
