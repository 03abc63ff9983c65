#pragma once
// The tangential springs of many pair contacts at once, in SIMD lanes: the frictional force
// pass (engine.cpp) gathers a chunk of its pairs' inputs here, runs laws::tangential across
// them, and adds the results in the list's order. The same bits as one contact at a time: every
// lane's operations are the scalar kernel's, correctly rounded at any width, with no fused
// multiply-add (the source is built with -ffp-contract=off) and picks for branches.
#include <array>
#include <cstddef>
#include <vector>

namespace densa::engine {

// A solid sphere's translation and rotation both load a tangential spring k_t: the coupled
// mode's stiffness over the mass is k_t (1/m + r^2/I) = 3.5 k_t / m.
inline constexpr double kTangentialModeFactor = 1.0 + 1.0 / 0.4;

// Contacts a chunk holds: its lanes' arrays take about 26 kB (chunks of 64 were no faster).
inline constexpr int kLaneChunk = 128;

// A frictional pair contact's spring inputs and results, struct of arrays (one lane each).
struct TangentialLanes {
  // In: the unit normal, the relative velocity of the centres (v_i - v_j), w_i l_i + w_j l_j
  // (the contact point's velocity from the rotations is its cross product with n), the
  // branch length D, the normal force, the law's contact radius, the stored spring.
  alignas(64) std::array<std::array<double, kLaneChunk>, 3> n, dv, wl, xi;
  alignas(64) std::array<double, kLaneChunk> D, f_n, a;
  // Out: the spring (into xi), F_t, n x F_t, the stiffness each body sees, work, friction work.
  alignas(64) std::array<std::array<double, kLaneChunk>, 3> f, nxf;
  alignas(64) std::array<double, kLaneChunk> stiffness, work, dissipated;
  std::array<std::size_t, kLaneChunk> contact;  // the lane's contact (its spring's index)
};

// What every lane shares: the pairs' friction coefficient and G*, the step the positions last
// moved by, and 1/lambda - 1 of each axis's last affine remap (periodic cells).
struct LaneInputs {
  double mu = 0.0, g_star = 0.0, dt = 0.0;
  std::array<double, 3> remap{};
};

// The springs of lanes [0, count): the contact point's displacement since the last step
// (translation; rotation about each centre at its lever; the periodic cell's affine remap of
// the branch vector, d_before - d_after), then the kernel at the law's contact radius. Runs
// tangential_lanes_in_use() (on x86-64 AVX-512, AVX2 or SSE2, the same bits).
void tangential_lanes(TangentialLanes& lanes, int count, const LaneInputs& in);

// Every variant this processor can run, widest first: the tests hold each against the scalar
// kernel.
struct LaneVariant {
  using Fn = void (*)(TangentialLanes&, int, const LaneInputs&);
  const char* key;   // avx512, avx2, sse2 (default off x86-64)
  const char* name;
  Fn run;
};
std::vector<LaneVariant> tangential_lanes_variants();

// The variant a run uses: the widest, or the one the environment's DENSA_LANES names (a key
// above; another value is said on stderr and the widest runs), fixed at first use.
const LaneVariant& tangential_lanes_in_use();

}  // namespace densa::engine
