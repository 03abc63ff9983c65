// Power-Voronoi cells: lattices give cubes, random packings tile the box, two unequal spheres
// match the radical-plane closed form; each test runs on both backends (voro++ and CGAL), and
// the two are held against each other face by face.
#include <catch2/catch.hpp>
#include <map>
#include <numbers>
#include <random>

#include "dem/common/error.hpp"
#include "dem/engine/packer.hpp"
#include "dem/voronoi/voronoi.hpp"

using namespace densa;
using namespace densa::engine;
using namespace densa::voronoi;

namespace {
constexpr double kRadius = 0.1e-3;  // mean radius of the random packings [m]

Packing random_spheres(int count, double polydispersity, double density, bool periodic,
                       unsigned seed) {
  PackOptions o;
  o.count = count;
  o.radius = kRadius;
  o.polydispersity = polydispersity;
  o.density = density;
  o.periodic = {periodic, periodic, periodic};
  o.seed = seed;
  return random_packing(o);
}

// c wrapped into the periodic box [lo, hi) along every axis.
void wrap_into(Eigen::Vector3d& c, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  for (int a = 0; a < 3; ++a) {
    const double L = hi[a] - lo[a];
    c[a] = lo[a] + std::fmod(std::fmod(c[a] - lo[a], L) + L, L);
  }
}
}  // namespace

TEST_CASE("A 2x2x2 simple-cubic lattice has cubic cells of the lattice spacing", "[voronoi]") {
  const Backend backend = GENERATE(Backend::voro, Backend::cgal);
  INFO("backend " << name_of(kBackends, backend));
  const double a = 0.3e-3;
  std::vector<Eigen::Vector3d> c;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) c.emplace_back(a * (i + 0.5), a * (j + 0.5), a * (k + 0.5));
  const std::vector<double> r(8, 0.15e-3);
  for (bool periodic : {true, false}) {
    const auto res = power_cells(c, r, {{0, 0, 0}, {2 * a, 2 * a, 2 * a}, {periodic, periodic, periodic}}, {.backend = backend});
    for (double v : res.volume) CHECK(v == Approx(a * a * a).epsilon(1e-10));
    for (double s : res.surface) CHECK(s == Approx(6 * a * a).epsilon(1e-10));
  }
}

TEST_CASE("Cells of random packings tile the box to 1e-9", "[voronoi]") {
  const Backend backend = GENERATE(Backend::voro, Backend::cgal);
  INFO("backend " << name_of(kBackends, backend));
  for (bool periodic : {true, false}) {
    const auto p = random_spheres(300, 0.4, 0.4, periodic, 7);
    const auto res = power_cells(p.centres, p.radii, {p.lo, p.hi, p.periodic}, {.backend = backend});
    double sum = 0.0;
    for (double v : res.volume) {
      CHECK(v > 0.0);
      sum += v;
    }
    CHECK(sum == Approx((p.hi - p.lo).prod()).epsilon(1e-9));
  }
}

TEST_CASE("Power cells of a loose polydisperse packing match a Monte-Carlo assignment", "[voronoi]") {
  const Backend backend = GENERATE(Backend::voro, Backend::cgal);
  INFO("backend " << name_of(kBackends, backend));
  // Independent of the triangulation: sample points uniformly and give each to the particle of
  // least power distance |x - c|^2 - R^2 (walls: the box clips; periodic: nearest image, valid
  // as every cell is much smaller than the box). Loose packings have the largest cells at the
  // boundary, which is where a too-thin layer of images would show.
  for (bool periodic : {true, false}) {
    const auto p = random_spheres(60, 0.5, 0.25, periodic, 3);
    const auto res = power_cells(p.centres, p.radii, {p.lo, p.hi, p.periodic}, {.backend = backend});
    const Eigen::Vector3d L = p.hi - p.lo;
    const int samples = 600000;
    std::vector<int> hits(p.centres.size(), 0);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int s = 0; s < samples; ++s) {
      const Eigen::Vector3d x = p.lo + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(L);
      int best = 0;
      double best_pw = 1e300;
      for (std::size_t i = 0; i < p.centres.size(); ++i) {
        Eigen::Vector3d d = x - p.centres[i];
        if (periodic)
          for (int a = 0; a < 3; ++a) d[a] -= L[a] * std::nearbyint(d[a] / L[a]);
        const double pw = d.squaredNorm() - p.radii[i] * p.radii[i];
        if (pw < best_pw) {
          best_pw = pw;
          best = static_cast<int>(i);
        }
      }
      ++hits[best];
    }
    for (std::size_t i = 0; i < p.centres.size(); ++i) {
      const double frac = res.volume[i] / L.prod();
      const double sigma = std::sqrt(frac * (1 - frac) / samples);
      INFO("particle " << i << (periodic ? " periodic" : " walls"));
      CHECK(std::abs(double(hits[i]) / samples - frac) < 5 * sigma);
    }
  }
}

TEST_CASE("The rho upper bound holds after the packing moved and the box shrank", "[voronoi]") {
  const Backend backend = GENERATE(Backend::voro, Backend::cgal);
  INFO("backend " << name_of(kBackends, backend));
  // Tessellate, move every particle by at most u off an affine shrink of the box, tessellate
  // again: no particle's new solid fraction exceeds the bound from its old cell.
  const auto p = random_spheres(400, 0.3, 0.5, true, 5);
  const double r_max = *std::max_element(p.radii.begin(), p.radii.end());
  const auto before = power_cells(p.centres, p.radii, {p.lo, p.hi, p.periodic}, {.backend = backend});
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u01(-1.0, 1.0);
  for (double J : {0.99, 0.96}) {
    for (double u_over_r : {0.005, 0.02, 0.05}) {
      const double u = u_over_r * kRadius, l = std::cbrt(J);
      std::vector<Eigen::Vector3d> x = p.centres;
      for (auto& c : x) {
        Eigen::Vector3d d(u01(rng), u01(rng), u01(rng));
        c = p.lo + (c - p.lo) * l + u * d / std::max(1.0, d.norm());
        wrap_into(c, p.lo, p.lo + (p.hi - p.lo) * l);  // into the shrunk box
      }
      const Eigen::Vector3d hi = p.lo + (p.hi - p.lo) * l;
      const auto after = power_cells(x, p.radii, {p.lo, hi, p.periodic}, {.backend = backend});
      double mean_slack = 0.0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double vs = 4.0 / 3.0 * std::numbers::pi * std::pow(p.radii[i], 3);
        const double bound = rho_upper_bound(vs / before.volume[i], before.volume[i],
                                             before.surface[i], J, u, r_max);
        const double rho = vs / after.volume[i];
        INFO("J " << J << " u/R " << u_over_r << " particle " << i);
        CHECK(rho <= bound);
        mean_slack += (bound - rho) / double(x.size());
      }
      // Informative, not vacuous, at small motion: within 0.1 of the truth on average (it
      // loosens linearly with u: the engine re-tessellates when it reaches rho0).
      if (u_over_r <= 0.005 && J >= 0.99) CHECK(mean_slack < 0.1);
    }
  }
}

TEST_CASE("First-order cell volumes follow a re-tessellation to second order", "[voronoi]") {
  const Backend backend = GENERATE(Backend::voro, Backend::cgal);
  INFO("backend " << name_of(kBackends, backend));
  // Stretch the box unequally, move every particle off that map by a random u, and tessellate
  // again: the error of first_order_volume falls as the square of the motion (halving the
  // motion quarters it), and is far below that of the cells scaled with the box.
  for (bool periodic : {true, false}) {
    const auto p = random_spheres(200, 0.3, 0.5, periodic, 11);
    const auto t = power_cells(p.centres, p.radii, {p.lo, p.hi, p.periodic}, {.backend = backend});
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> u01(-1.0, 1.0);
    std::vector<Eigen::Vector3d> dir(p.centres.size());
    for (auto& d : dir) {
      d = {u01(rng), u01(rng), u01(rng)};
      d /= std::max(1.0, d.norm());
    }
    std::vector<double> err_first, err_scaled;
    for (double h : {0.02, 0.01, 0.005}) {
      const Eigen::Vector3d e = h * Eigen::Vector3d(1.0, -0.5, 2.0);
      std::vector<Eigen::Vector3d> u(dir.size()), x(dir.size());
      const Eigen::Vector3d hi = p.lo + (p.hi - p.lo).cwiseProduct(Eigen::Vector3d::Ones() + e);
      for (std::size_t i = 0; i < x.size(); ++i) {
        u[i] = h * kRadius * dir[i];
        x[i] = p.lo + (p.centres[i] - p.lo).cwiseProduct(Eigen::Vector3d::Ones() + e) + u[i];
        if (periodic) wrap_into(x[i], p.lo, hi);
      }
      const auto after = power_cells(x, p.radii, {p.lo, hi, p.periodic}, {.backend = backend});
      const double J = (1 + e[0]) * (1 + e[1]) * (1 + e[2]);
      double first = 0.0, scaled = 0.0, sum = 0.0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double v = first_order_volume(t, i, e, u);
        sum += v;
        first = std::max(first, std::abs(v - after.volume[i]) / t.volume[i]);
        scaled = std::max(scaled, std::abs(J * t.volume[i] - after.volume[i]) / t.volume[i]);
      }
      INFO("periodic " << periodic << " h " << h);
      // The first-order changes cancel in the sum: the cells still tile the stretched box.
      CHECK(sum == Approx((hi - p.lo).prod()).epsilon(1e-6));
      err_first.push_back(first);
      err_scaled.push_back(scaled);
    }
    INFO("periodic " << periodic << " errors " << err_first[0] << " " << err_first[1] << " "
                     << err_first[2] << " scaled " << err_scaled[0]);
    CHECK(err_first[0] / err_first[1] > 3.0);
    CHECK(err_first[1] / err_first[2] > 3.0);
    CHECK(err_first[2] < 0.05 * err_scaled[2]);
  }
}

TEST_CASE("First-order volumes of lattice cells under an unequal stretch are exact", "[voronoi]") {
  const Backend backend = GENERATE(Backend::voro, Backend::cgal);
  INFO("backend " << name_of(kBackends, backend));
  // Equal spheres on a simple-cubic lattice, carried by a box stretch e: every cell stays a
  // box of the stretched spacing, V = a^3 (1+e_x)(1+e_y)(1+e_z), which the first-order update
  // reproduces exactly (its affine part is J V plus a deviation that vanishes here). One
  // sphere in a periodic cube (every face is one with its own image) and a 2x2x2 lattice
  // between walls (faces with mirrors); a uniform displacement u changes nothing either.
  const double a = 0.3e-3, r = 0.12e-3;
  const Eigen::Vector3d e(0.01, -0.02, 0.005);
  const double J = (1 + e[0]) * (1 + e[1]) * (1 + e[2]);
  for (int k : {1, 2}) {
    std::vector<Eigen::Vector3d> c;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j)
        for (int l = 0; l < k; ++l) c.emplace_back(a * (i + 0.5), a * (j + 0.5), a * (l + 0.5));
    const bool periodic = k == 1;
    const VoronoiBox box{{0, 0, 0}, {k * a, k * a, k * a}, {periodic, periodic, periodic}};
    const auto t = power_cells(c, std::vector<double>(c.size(), r), box, {.backend = backend});
    const std::vector<Eigen::Vector3d> none(c.size(), Eigen::Vector3d::Zero());
    // Walls: a uniform shift would move spheres against a wall, so only the periodic cell
    // takes one.
    const std::vector<Eigen::Vector3d> shift(c.size(), Eigen::Vector3d(0.01 * a, -0.02 * a, 0.03 * a));
    for (std::size_t i = 0; i < c.size(); ++i) {
      INFO("lattice " << k << " particle " << i);
      CHECK(first_order_volume(t, i, e, none) == Approx(a * a * a * J).epsilon(1e-12));
      if (periodic) CHECK(first_order_volume(t, i, e, shift) == Approx(a * a * a * J).epsilon(1e-12));
    }
  }
}

TEST_CASE("Power cells on two threads are those on one", "[voronoi]") {
  const Backend backend = GENERATE(Backend::voro, Backend::cgal);
  INFO("backend " << name_of(kBackends, backend));
  // 1200 spheres: the cells split at 512 sites per thread. Each cell's faces are summed in
  // the neighbours' order whatever thread gathered them, so the results agree bit for bit.
  for (bool periodic : {true, false}) {
    const auto p = random_spheres(1200, 0.3, 0.55, periodic, 13);
    const VoronoiBox box{p.lo, p.hi, p.periodic};
    const auto one = power_cells(p.centres, p.radii, box, {.backend = backend});
    const auto two = power_cells(p.centres, p.radii, box, {.backend = backend, .threads = 2});
    INFO("periodic " << periodic);
    CHECK(one.volume == two.volume);
    CHECK(one.surface == two.surface);
    CHECK(one.grad_self == two.grad_self);
    CHECK(one.grad_box == two.grad_box);
    CHECK(one.face_start == two.face_start);
    REQUIRE(one.faces.size() == two.faces.size());
    bool same = true;
    for (std::size_t k = 0; k < one.faces.size(); ++k)
      same = same && one.faces[k].other == two.faces[k].other &&
             one.faces[k].flip == two.faces[k].flip && one.faces[k].grad_other == two.faces[k].grad_other;
    CHECK(same);
    CHECK(one.needed_margin == two.needed_margin);  // CGAL's image layer; voro++ has none
  }
}

TEST_CASE("Two unequal spheres: cells bounded by the radical planes", "[voronoi]") {
  const Backend backend = GENERATE(Backend::voro, Backend::cgal);
  INFO("backend " << name_of(kBackends, backend));
  // Periodic along x with two spheres: the radical plane of centres d apart with radii r1, r2
  // lies t = (d^2 + r1^2 - r2^2) / (2 d) from the first centre.
  const double L = 1.0, ly = 0.3, lz = 0.25, r1 = 0.2, r2 = 0.1, x1 = 0.2, x2 = 0.65;
  const auto res = power_cells({{x1, 0.1, 0.1}, {x2, 0.1, 0.1}}, {r1, r2},
                               {{0, 0, 0}, {L, ly, lz}, {true, true, true}}, {.backend = backend});
  auto t = [&](double d) { return (d * d + r1 * r1 - r2 * r2) / (2 * d); };
  const double len1 = t(x2 - x1) + t(L - (x2 - x1));
  CHECK(res.volume[0] == Approx(len1 * ly * lz).epsilon(1e-10));
  CHECK(res.volume[1] == Approx((L - len1) * ly * lz).epsilon(1e-10));
}

TEST_CASE("A particle outside the box is refused", "[voronoi]") {
  const Backend backend = GENERATE(Backend::voro, Backend::cgal);
  INFO("backend " << name_of(kBackends, backend));
  CHECK_THROWS_AS(power_cells({{0.5, 0.5, 0.5}, {1.5, 0.5, 0.5}}, {0.1, 0.1},
                              {{0, 0, 0}, {1, 1, 1}, {false, false, false}}, {.backend = backend}),
                  SimulationError);
  CHECK_THROWS_AS(power_cells({}, {}, {}, {.backend = backend}), InputError);
}

TEST_CASE("A hidden sphere is reported by its index", "[voronoi]") {
  const Backend backend = GENERATE(Backend::voro, Backend::cgal);
  INFO("backend " << name_of(kBackends, backend));
  // Sphere 1 (r = 0.05) sits inside sphere 0 (r = 0.3): its power distance is larger than its
  // big neighbour's everywhere, so its cell is empty. Sphere 2 keeps the box closable.
  const std::vector<Eigen::Vector3d> c{{0.5, 0.5, 0.5}, {0.55, 0.5, 0.5}, {0.2, 0.2, 0.2}};
  const std::vector<double> r{0.3, 0.05, 0.1};
  try {
    power_cells(c, r, VoronoiBox{{0, 0, 0}, {1, 1, 1}, {true, true, true}}, {.backend = backend});
    FAIL("no error for a hidden sphere");
  } catch (const EmptyCellError& e) {
    CHECK(e.particle == 1);
    CHECK_THAT(std::string(e.what()), Catch::Contains("particle 1 has an empty power cell"));
  }
}

TEST_CASE("voro++ and CGAL give the same cells, faces and derivatives", "[voronoi]") {
  // Two independent constructions of the power diagram (cutting each cell by radical planes;
  // dual of the regular triangulation with explicit images): every volume, surface and
  // derivative agrees to rounding, and so does every face's derivative, matched by the site
  // across it (particle and flip). Periodic, walls, and a mix; polydisperse, loose and dense.
  struct Scene {
    double polydispersity, density;
    std::array<bool, 3> periodic;
  };
  for (const Scene& sc : {Scene{0.3, 0.55, {true, true, true}}, Scene{0.5, 0.3, {false, false, false}},
                          Scene{0.2, 0.58, {true, true, false}}}) {
    PackOptions o;
    o.count = 500;
    o.radius = kRadius;
    o.polydispersity = sc.polydispersity;
    o.density = sc.density;  // below the packer's 0.6
    o.periodic = sc.periodic;
    o.seed = 21;
    const Packing p = random_packing(o);
    const VoronoiBox box{p.lo, p.hi, p.periodic};
    const auto v = power_cells(p.centres, p.radii, box, {.backend = Backend::voro});
    const auto g = power_cells(p.centres, p.radii, box, {.backend = Backend::cgal});
    const double vol = (p.hi - p.lo).prod() / 500, area = std::pow(vol, 2.0 / 3.0);
    double worst_v = 0, worst_s = 0, worst_grad = 0, worst_face = 0;
    for (std::size_t i = 0; i < p.centres.size(); ++i) {
      worst_v = std::max(worst_v, std::abs(v.volume[i] - g.volume[i]) / vol);
      worst_s = std::max(worst_s, std::abs(v.surface[i] - g.surface[i]) / area);
      worst_grad = std::max({worst_grad, (v.grad_self[i] - g.grad_self[i]).norm() / area,
                             (v.grad_box[i] - g.grad_box[i]).norm() / vol});
      // Faces by the site across: the sum of grad_other over each (particle, flip).
      std::map<std::pair<int, int>, Eigen::Vector3d> fv, fg;
      for (int k = v.face_start[i]; k < v.face_start[i + 1]; ++k) {
        auto& s = fv.try_emplace({v.faces[k].other, v.faces[k].flip}, Eigen::Vector3d::Zero()).first->second;
        s += v.faces[k].grad_other;
      }
      for (int k = g.face_start[i]; k < g.face_start[i + 1]; ++k) {
        auto& s = fg.try_emplace({g.faces[k].other, g.faces[k].flip}, Eigen::Vector3d::Zero()).first->second;
        s += g.faces[k].grad_other;
      }
      for (const auto* m : {&fv, &fg})
        for (const auto& [key, grad] : *m) {
          const auto& other = m == &fv ? fg : fv;
          const auto it = other.find(key);
          const Eigen::Vector3d o2 = it == other.end() ? Eigen::Vector3d::Zero() : it->second;
          worst_face = std::max(worst_face, (grad - o2).norm() / area);
        }
    }
    INFO("periodic " << sc.periodic[0] << sc.periodic[1] << sc.periodic[2] << " volume " << worst_v
                     << " surface " << worst_s << " gradients " << worst_grad << " faces " << worst_face);
    CHECK(worst_v < 1e-10);
    CHECK(worst_s < 1e-9);
    CHECK(worst_grad < 1e-8);
    CHECK(worst_face < 1e-8);
    CHECK(v.total == Approx(g.total).epsilon(1e-12));
  }
}

TEST_CASE("A nearly degenerate lattice voro++ gets wrong falls back to the exact cells", "[voronoi]") {
  // 4x4x4 simple-cubic spheres, periodic, every centre moved by up to 1e-11 of the spacing:
  // voro++'s tolerance (1e-11 of its unit, here the spacing) misses cuts in some of these, and
  // its cells then overlap, or one is cut away to nothing. The result must still be the
  // lattice's (every cell a^3 to 1e-9), from CGAL when voro++'s cells did not tile or one came
  // out empty; the seeds below include such cases (found by a search over 2000 trials, of
  // which 50 failed), so the fallback is exercised.
  const double a = 1.9e-4, L = 4 * a;
  int fallbacks = 0;
  for (unsigned seed = 0; seed < 40; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Eigen::Vector3d> c;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 4; ++k)
          c.push_back(Eigen::Vector3d((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a) +
                      1e-11 * a * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const auto res = power_cells(c, std::vector<double>(c.size(), 1e-4), {{0, 0, 0}, {L, L, L}, {true, true, true}});
    INFO("seed " << seed);
    CHECK(res.total == Approx(L * L * L).epsilon(1e-12));
    for (double v : res.volume) CHECK(v == Approx(a * a * a).epsilon(1e-9));
    fallbacks += res.backend == Backend::cgal;
  }
  CHECK(fallbacks > 0);  // the case the fallback is for did occur
}
