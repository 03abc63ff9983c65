#pragma once
// Deterministic chunks shared by the engine's passes and the tessellation: contiguous chunks,
// one per thread of the caller's team (team.hpp), whose partial results are combined in chunk
// order, so that a run gives the same numbers for a given thread count.
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

#include "dem/common/team.hpp"

namespace densa::inline common {

// How many chunks (threads) a pass over n items uses: at least 512 items each.
inline int chunk_count(int threads, std::size_t n) {
  return std::max(1, std::min<int>(threads, static_cast<int>(n / 512) + 1));
}

// Where chunk k of `count` contiguous chunks of [0, n) starts (chunk k ends where k + 1 starts).
inline std::size_t chunk_start(std::size_t n, int k, int count) {
  return n * static_cast<std::size_t>(k) / static_cast<std::size_t>(count);
}

// Runs f(t, begin, end) on `count` contiguous chunks of [0, n), one per thread; one chunk
// calls f directly.
template <class F>
void for_static_chunks(int count, std::size_t n, F&& f) {
  if (count <= 1) {
    f(0, std::size_t{0}, n);
    return;
  }
  run_team(count, [&](int t) { f(t, chunk_start(n, t, count), chunk_start(n, t + 1, count)); });
}

// chunk_count(threads, n) chunks, one per thread (the volume-conserving radii, and work that
// sets up state per thread, as the tessellation's containers); partial
// results kept per chunk and combined in chunk order keep a run deterministic for a thread
// count.
template <class F>
void for_chunks(int threads, std::size_t n, F&& f) {
  for_static_chunks(chunk_count(threads, n), n, std::forward<F>(f));
}

// How many groups (threads) for_chunk_groups splits `chunks` chunks into.
inline int chunk_groups(int threads, int chunks) { return std::max(1, std::min(threads, std::max(1, chunks))); }

// Runs f(k, begin, end) on `chunks` contiguous chunks of [0, n), the chunks in `threads`
// contiguous groups, one group a thread, so that a thread takes the same share of the
// particles build after build (the neighbour search and join: chunks as many as a
// multiple of the threads split as the integration). Partial results kept per chunk and
// combined in chunk order are the same for any thread count. Handed out as threads came free,
// the chunks' positions, lists and old lists were on the other core for half of them: the
// search took 24 % more processor time on two threads than on one (bench/README.md).
template <class F>
void for_chunk_groups(int threads, std::size_t n, int chunks, F&& f) {
  chunks = std::max(1, chunks);
  for_static_chunks(chunk_groups(threads, chunks), static_cast<std::size_t>(chunks),
                    [&](int, std::size_t kb, std::size_t ke) {
                      for (std::size_t k = kb; k < ke; ++k) {
                        const int c = static_cast<int>(k);
                        f(c, chunk_start(n, c, chunks), chunk_start(n, c + 1, chunks));
                      }
                    });
}

// The groups of for_chunk_groups(threads, n, chunks, ...), each as one span: f(g, begin, end)
// over the items of group g's chunks, on the thread that runs those chunks (work a thread does
// once for its chunks, as the neighbour build's wrap and cell counts).
template <class F>
void for_chunk_group_spans(int threads, std::size_t n, int chunks, F&& f) {
  chunks = std::max(1, chunks);
  for_static_chunks(chunk_groups(threads, chunks), static_cast<std::size_t>(chunks),
                    [&](int g, std::size_t kb, std::size_t ke) {
                      f(g, chunk_start(n, static_cast<int>(kb), chunks), chunk_start(n, static_cast<int>(ke), chunks));
                    });
}

// The chunks of one of the engine's light passes over n particles that read what no thread
// just wrote (the local density's checks; the rebuild test before the first step): one a
// thread, of at least 4096 particles each. Lighter chunks cost more to hand out than they
// save: at 4000 particles such passes took 1.5-2 times as long on two threads as on one
// (bench/README.md);
// a share handed out as threads come free was slower still. The integration is not one of
// them: each force-pass thread integrates its own particles, reading the rows where it left
// them (on one thread it took 1.5 times as long).
inline int pass_chunks(int threads, std::size_t n) {
  return std::max(1, std::min<int>(threads, static_cast<int>(n / 4096)));
}
template <class F>
void for_pass(int threads, std::size_t n, F&& f) {
  for_static_chunks(pass_chunks(threads, n), n, std::forward<F>(f));
}

// The largest value(i) over [0, n), from `init`, split over threads (max is exact, so the
// result does not depend on the split). Pass `smallest` for the minimum instead.
template <class F>
double largest_of(int threads, std::size_t n, double init, F&& value, bool smallest = false) {
  auto pick = [smallest](double a, double b) { return smallest ? std::min(a, b) : std::max(a, b); };
  std::vector<double> part(pass_chunks(threads, n), init);
  for_pass(threads, n, [&](int t, std::size_t b, std::size_t e) {
    double w = init;
    for (std::size_t i = b; i < e; ++i) w = pick(w, value(i));
    part[t] = w;
  });
  double w = init;
  for (double p : part) w = pick(w, p);
  return w;
}

}  // namespace densa::inline common
