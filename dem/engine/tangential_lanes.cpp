#include "dem/engine/tangential_lanes.hpp"

#include "dem/laws/tangential.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace densa::engine {

namespace {

// The loop, inlined into one copy for each vector width: the copies differ in instructions,
// not in arithmetic. No `omp simd`: it keeps the kernel's small arrays in memory, one per lane;
// left to itself GCC takes them apart and vectorizes the loop (checked with -fopt-info-vec),
// since this file is built without trapping floating point: both sides of a pick may be
// computed.
[[gnu::always_inline]] inline void lanes_loop(TangentialLanes& L, int count, const LaneInputs& in) {
  // Read once, before the loop: read in it, they could alias the lanes' stores as far as the
  // compiler knows, and the loop would not vectorize.
  const double dt = in.dt, mu = in.mu, g_star = in.g_star, m0 = in.remap[0], m1 = in.remap[1], m2 = in.remap[2];
  for (int l = 0; l < count; ++l) {
    const double n0 = L.n[0][l], n1 = L.n[1][l], n2 = L.n[2][l], D = L.D[l];
    const double w0 = L.wl[0][l], w1 = L.wl[1][l], w2 = L.wl[2][l];
    // (v_i - v_j + wl x n) dt + remap D n
    const laws::Vec3<double> du{(L.dv[0][l] + (w1 * n2 - w2 * n1)) * dt + m0 * D * n0,
                                (L.dv[1][l] + (w2 * n0 - w0 * n2)) * dt + m1 * D * n1,
                                (L.dv[2][l] + (w0 * n1 - w1 * n0)) * dt + m2 * D * n2};
    laws::TangentialState<double> s{{L.xi[0][l], L.xi[1][l], L.xi[2][l]}, 0.0};
    const auto o = laws::tangential<double>({n0, n1, n2}, du, L.f_n[l], L.a[l], {mu, g_star}, s);
    for (int c = 0; c < 3; ++c) {
      L.xi[c][l] = s.xi[c];
      L.f[c][l] = o.force[c];
    }
    L.nxf[0][l] = n1 * o.force[2] - n2 * o.force[1];
    L.nxf[1][l] = n2 * o.force[0] - n0 * o.force[2];
    L.nxf[2][l] = n0 * o.force[1] - n1 * o.force[0];
    L.stiffness[l] = kTangentialModeFactor * o.stiffness;
    L.work[l] = o.work;
    L.dissipated[l] = o.dissipated;
  }
}

void lanes_baseline(TangentialLanes& L, int count, const LaneInputs& in) { lanes_loop(L, count, in); }
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define DENSA_LANE_WIDTHS 1
[[gnu::target("arch=x86-64-v3")]] void lanes_avx2(TangentialLanes& L, int count, const LaneInputs& in) {
  lanes_loop(L, count, in);
}
[[gnu::target("arch=x86-64-v4")]] void lanes_avx512(TangentialLanes& L, int count, const LaneInputs& in) {
  lanes_loop(L, count, in);
}
#endif

}  // namespace

std::vector<LaneVariant> tangential_lanes_variants() {
  std::vector<LaneVariant> v;
#ifdef DENSA_LANE_WIDTHS
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4")) v.push_back({"avx512", "AVX-512 (x86-64-v4)", lanes_avx512});
  if (__builtin_cpu_supports("x86-64-v3")) v.push_back({"avx2", "AVX2 (x86-64-v3)", lanes_avx2});
  v.push_back({"sse2", "SSE2 (x86-64)", lanes_baseline});
#else
  v.push_back({"default", "the compiler's default", lanes_baseline});
#endif
  return v;
}

const LaneVariant& tangential_lanes_in_use() {
  static const LaneVariant chosen = [] {
    const auto variants = tangential_lanes_variants();
    // DENSA_LANES names a narrower width to run (benchmarks of what a processor without the
    // wider one would see); the results are the same bits at every width.
    const char* want = std::getenv("DENSA_LANES");
    if (!want || !*want) return variants.front();
    std::string keys;
    for (const auto& v : variants) {
      if (std::strcmp(v.key, want) == 0) return v;
      keys += (keys.empty() ? "" : ", ") + std::string(v.key);
    }
    std::fprintf(stderr, "densa: DENSA_LANES=%s is not one of this processor's lane widths (%s); running %s\n",
                 want, keys.c_str(), variants.front().key);
    return variants.front();
  }();
  return chosen;
}

void tangential_lanes(TangentialLanes& lanes, int count, const LaneInputs& in) {
  static const LaneVariant::Fn run = tangential_lanes_in_use().run;
  run(lanes, count, in);
}

}  // namespace densa::engine
