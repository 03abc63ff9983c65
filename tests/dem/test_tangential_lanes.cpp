// The frictional force pass runs the pairs' tangential springs across contacts in SIMD lanes
// (dem/engine/tangential_lanes.hpp). Each lane must give the scalar kernel's bits for that
// contact, in every branch of the kernel: a new spring, a spring tilted a little or a lot out
// of the new contact plane, one turned onto the normal (lost), sticking and sliding.
#include <catch2/catch.hpp>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "dem/engine/tangential_lanes.hpp"
#include "dem/laws/tangential.hpp"

using namespace densa;
using namespace densa::engine;

namespace {

Eigen::Vector3d unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

}  // namespace

TEST_CASE("Tangential lanes: every lane is the scalar kernel's contact, bit for bit", "[dem][friction][lanes]") {
  // Every vector width this processor runs (on x86-64: AVX-512, AVX2, SSE2), each on the same
  // contacts; the run takes the widest.
  const auto variants = tangential_lanes_variants();
  REQUIRE(!variants.empty());
  for (const auto& variant : variants) {
  INFO("variant " << variant.name);
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const LaneInputs in{0.3, 20e9, 2e-8, {1e-6, -2e-6, 3e-7}};
  const double radius = 1e-4;
  int kinds[6] = {};  // new, slightly tilted, strongly tilted, lost, sliding, sticking
  for (int batch = 0; batch < 8; ++batch) {
    TangentialLanes L{};
    const int count = batch == 7 ? 37 : kLaneChunk;  // a short last chunk as well
    for (int l = 0; l < count; ++l) {
      const Eigen::Vector3d n = unit(rng);
      const int kind = l % 4;  // the stored spring: none, tilted by 1e-3 or 0.1 rad, along n
      Eigen::Vector3d xi = Eigen::Vector3d::Zero();
      if (kind != 0) {
        const Eigen::Vector3d t = n.cross(unit(rng)).normalized();
        const double tilt = kind == 1 ? 1e-3 : kind == 2 ? 0.1 : M_PI / 2;
        xi = (std::cos(tilt) * t + std::sin(tilt) * n) * (1e-9 * (0.5 + u(rng)));
        if (kind == 3) xi = n * 1e-9;
      }
      for (int c = 0; c < 3; ++c) {
        L.n[c][l] = n[c];
        L.dv[c][l] = 1e-2 * (u(rng) - 0.5);
        L.wl[c][l] = 1e-2 * (u(rng) - 0.5) * radius;
        L.xi[c][l] = xi[c];
      }
      L.D[l] = 2.0 * radius * (1.0 - 1e-3 * u(rng));
      // Normal forces from a tenth to ten times the one that holds the spring: both sides of
      // the Coulomb cone.
      L.f_n[l] = 1e-3 * std::pow(10.0, 2.0 * u(rng) - 1.0);
      L.a[l] = 1e-6 * (0.5 + u(rng));
    }
    const TangentialLanes before = L;
    variant.run(L, count, in);
    for (int l = 0; l < count; ++l) {
      const Eigen::Vector3d n(before.n[0][l], before.n[1][l], before.n[2][l]);
      const Eigen::Vector3d dv(before.dv[0][l], before.dv[1][l], before.dv[2][l]);
      const Eigen::Vector3d wl(before.wl[0][l], before.wl[1][l], before.wl[2][l]);
      // The contact point's displacement as the one-contact pass took it.
      Eigen::Vector3d du = (dv + wl.cross(n)) * in.dt;
      for (int a = 0; a < 3; ++a) du[a] += in.remap[a] * before.D[l] * n[a];
      laws::TangentialState<double> s{{before.xi[0][l], before.xi[1][l], before.xi[2][l]}, 0.0};
      const double len2_before = s.xi[0] * s.xi[0] + s.xi[1] * s.xi[1] + s.xi[2] * s.xi[2];
      const auto o = laws::tangential<double>({n[0], n[1], n[2]}, {du[0], du[1], du[2]}, before.f_n[l],
                                              before.a[l], {in.mu, in.g_star}, s);
      const Eigen::Vector3d f(o.force[0], o.force[1], o.force[2]);
      const Eigen::Vector3d nxf = n.cross(f);
      INFO("batch " << batch << " lane " << l);
      for (int c = 0; c < 3; ++c) {
        CHECK(L.xi[c][l] == s.xi[c]);
        CHECK(L.f[c][l] == f[c]);
        CHECK(L.nxf[c][l] == nxf[c]);
      }
      CHECK(L.stiffness[l] == kTangentialModeFactor * o.stiffness);
      CHECK(L.work[l] == o.work);
      CHECK(L.dissipated[l] == o.dissipated);
      // Independently of the kernel: a sliding spring's force sits on the Coulomb cone, a
      // sticking one inside it, and the force is in the contact plane.
      const double cone = in.mu * before.f_n[l];
      const double f_len = std::sqrt(L.f[0][l] * L.f[0][l] + L.f[1][l] * L.f[1][l] + L.f[2][l] * L.f[2][l]);
      if (o.sliding) {
        CHECK(f_len == Approx(cone).epsilon(1e-12));
        CHECK(L.dissipated[l] > 0.0);
      } else {
        CHECK(f_len <= cone * (1.0 + 1e-12));
        CHECK(L.dissipated[l] == 0.0);
      }
      CHECK(std::abs(n.dot(Eigen::Vector3d(L.f[0][l], L.f[1][l], L.f[2][l]))) <= 1e-12 * cone);
      const int k = l % 4;
      if (k == 0) ++kinds[0];
      if (k == 1 && len2_before > 0) ++kinds[1];
      if (k == 2) ++kinds[2];
      if (k == 3) ++kinds[3];
      ++kinds[o.sliding ? 4 : 5];
    }
  }
  // Every branch of the kernel was taken.
  for (int k = 0; k < 6; ++k) CHECK(kinds[k] > 20);
  }
}

TEST_CASE("Tangential lanes: the run takes the widest variant", "[dem][friction][lanes]") {
  // The same contacts through tangential_lanes and through the first variant: the same bits
  // (and, on x86-64 GCC builds, three variants where the processor has AVX-512).
  TangentialLanes a{}, b{};
  for (int l = 0; l < 16; ++l) {
    for (int c = 0; c < 3; ++c) {
      a.n[c][l] = c == 2 ? 1.0 : 0.0;
      a.dv[c][l] = 1e-3 * (l + 1) * (c == 0 ? 1.0 : -0.5);
      a.xi[c][l] = c == 1 ? 1e-10 * l : 0.0;
    }
    a.D[l] = 2e-4;
    a.f_n[l] = 1e-4 * (l + 1);
    a.a[l] = 1e-6;
  }
  b = a;
  const LaneInputs in{0.3, 20e9, 1e-8, {0.0, 0.0, 0.0}};
  tangential_lanes(a, 16, in);
  tangential_lanes_variants().front().run(b, 16, in);
  for (int l = 0; l < 16; ++l)
    for (int c = 0; c < 3; ++c) {
      CHECK(a.f[c][l] == b.f[c][l]);
      CHECK(a.xi[c][l] == b.xi[c][l]);
    }
}
