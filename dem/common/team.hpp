#pragma once
// The threads of the engine's passes: one team per calling thread, whose workers stay between
// passes and wait for the next one spinning, then asleep. An OpenMP region (libgomp) costs
// 2.9 us a fork and join on two cores that hand a cache line over in 200 ns, a team's pass
// 0.45 us (a flag each way): at 4000 spheres a step is 85-220 us on two threads, and the
// engine forks once a step (bench/README.md, "A team instead of an OpenMP region").
#include <atomic>
#include <cstddef>
#include <exception>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace densa::inline common {

// A spin-wait's pause: the processor slows the loop and lets the other hardware thread run.
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

class Team {
 public:
  // The calling thread's team (created on first use, its workers joined when the thread ends).
  static Team& mine();

  // Runs task(t) for t in [0, count): t = 0 on the calling thread, each other on a worker of
  // its own (the same worker for a t pass after pass, so that a thread's share stays in its
  // core's cache). Returns when all are done; the first exception a task threw is rethrown.
  // A pass started from inside a task (of any team) runs its tasks in order on that thread.
  template <class F>
  void run(int count, F&& task) {
    auto call = [](void* f, int t) { (*static_cast<std::remove_reference_t<F>*>(f))(t); };
    run_erased(count, call, &task);
  }

  Team() = default;
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  ~Team();

 private:
  struct Worker;
  void run_erased(int count, void (*call)(void*, int), void* task);
  void grow(int workers);
  // In a forked child: forgets the parent's workers (their threads do not exist here) without
  // joining them, and says so.
  bool leave_parents_workers();

  std::vector<std::unique_ptr<Worker>> workers_;
  long forks_ = 0;       // the process's forks when the workers were started (see team.cpp)
  int processors_ = 0;   // the processors the calling thread may use (0: not asked yet)
};

// Runs task(t) for t in [0, count) on the calling thread's team; one task calls it directly.
template <class F>
void run_team(int count, F&& task) {
  if (count <= 1) {
    task(0);
    return;
  }
  Team::mine().run(count, std::forward<F>(task));
}

}  // namespace densa::inline common
