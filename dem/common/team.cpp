#include "dem/common/team.hpp"

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <thread>

namespace densa::inline common {
namespace {

// Forks of this process so far, counted in the child: a forked child has only the thread that
// forked, so a team that has workers from before the fork starts new ones (its old workers'
// threads do not exist there; waiting for them would hang a pool of processes for ever).
std::atomic<long> forks{0};
const bool counting_forks = [] {
  pthread_atfork(nullptr, nullptr, [] { forks.fetch_add(1, std::memory_order_relaxed); });
  return true;
}();

// How long an idle worker spins before it sleeps: longer than the serial work between two of
// a run's passes (a step's bookkeeping, an output point), short enough not to hold a core
// that another process could use (libgomp's default spin is of the same order).
constexpr auto kSpin = std::chrono::microseconds(300);

// How many times the caller looks at a worker's `done` before it sleeps on it: 0.3 ms on this
// EPYC VM (a pause each), far longer than the force pass's threads end apart (2 us at 4000
// spheres), as long as an idle worker spins.
constexpr int kCallerSpins = 1 << 14;

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Whether this thread is running a task of a pass (a worker's, or the caller's task 0).
thread_local bool in_task = false;

// Runs one task with in_task set, as the flag was before after it (also when it throws).
void call_task(void (*call)(void*, int), void* task, int t) {
  struct Mark {
    bool before = in_task;
    Mark() { in_task = true; }
    ~Mark() { in_task = before; }
  } mark;
  call(task, t);
}

}  // namespace

// A worker's flags on lines of their own: `go` is written by the caller and read by the
// worker, `done` the other way.
struct Team::Worker {
  alignas(64) std::atomic<long> go{0};
  std::atomic<bool> asleep{false};
  void (*call)(void*, int) = nullptr;
  void* task = nullptr;
  int t = 0;
  long want = 0;  // the caller's: the pass it waits for
  std::chrono::nanoseconds spin = kSpin;  // how long to spin after this pass before sleeping
  alignas(64) std::atomic<long> done{0};
  std::atomic<bool> awaited{false};  // the caller sleeps on `done` (as `asleep` for `go`)
  std::exception_ptr error;
  alignas(64) std::thread thread;

  static constexpr long kQuit = -1;

  void loop() {
    long seen = 0;
    std::chrono::nanoseconds spin_now = kSpin;  // the last pass's `spin`, read with its `go`
    while (true) {
      long g = go.load(std::memory_order_acquire);
      if (g == seen) {
        const auto until = std::chrono::steady_clock::now() + spin_now;
        for (int k = 1; (g = go.load(std::memory_order_acquire)) == seen; ++k) {
          relax();
          if (k % 64 == 0 && std::chrono::steady_clock::now() > until) {
            // Asleep: the caller wakes a worker it sees asleep after setting `go` (both
            // sequentially consistent, so one of the two sees the other's store).
            asleep.store(true, std::memory_order_seq_cst);
            while ((g = go.load(std::memory_order_seq_cst)) == seen) go.wait(seen, std::memory_order_seq_cst);
            asleep.store(false, std::memory_order_relaxed);
            break;
          }
        }
      }
      if (g == kQuit) return;
      seen = g;
      spin_now = spin;  // the caller writes it for the next pass once `done` is stored
      try {
        call_task(call, task, t);
      } catch (...) {
        error = std::current_exception();
      }
      done.store(g, std::memory_order_seq_cst);
      if (awaited.load(std::memory_order_seq_cst)) done.notify_one();
    }
  }
};

Team& Team::mine() {
  thread_local Team team;
  return team;
}

Team::~Team() {
  if (forks_ != forks.load(std::memory_order_relaxed)) {  // a forked child's copy: as grow()
    for (auto& w : workers_) (void)w.release();
    return;
  }
  for (auto& w : workers_) {
    w->go.store(Worker::kQuit, std::memory_order_seq_cst);
    w->go.notify_one();
    w->thread.join();
  }
}

void Team::grow(int workers) {
  if (processors_ == 0) {  // the processors this thread may run on
    cpu_set_t set;
    processors_ = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 1;
  }
  if (forks_ != forks.load(std::memory_order_relaxed)) {
    for (auto& w : workers_) (void)w.release();  // their threads are the parent's: left, not joined
    workers_.clear();
    forks_ = forks.load(std::memory_order_relaxed);
  }
  while (static_cast<int>(workers_.size()) < workers) {
    auto w = std::make_unique<Worker>();
    Worker* raw = w.get();
    w->thread = std::thread([raw] { raw->loop(); });
    workers_.push_back(std::move(w));
  }
}

void Team::run_erased(int count, void (*call)(void*, int), void* task) {
  if (in_task || count <= 1) {  // nested (or one task): in order on the caller
    for (int t = 0; t < count; ++t) call(task, t);
    return;
  }
  grow(count - 1);
  // More tasks than processors: a spinning thread holds a processor that a task waits for, so
  // every thread sleeps almost at once (as libgomp throttles its spin; 20000 passes of three
  // tasks on two processors took 9.9 s with the full spin).
  const bool crowded = count > processors_;
  for (int t = 1; t < count; ++t) {
    Worker& w = *workers_[t - 1];
    w.call = call;
    w.task = task;
    w.t = t;
    w.error = nullptr;
    w.spin = crowded ? std::chrono::nanoseconds(0) : std::chrono::nanoseconds(kSpin);
    w.want = w.done.load(std::memory_order_relaxed) + 1;
    w.go.store(w.want, std::memory_order_seq_cst);
    if (w.asleep.load(std::memory_order_seq_cst)) w.go.notify_one();
  }
  std::exception_ptr error;
  try {
    call_task(call, task, 0);
  } catch (...) {
    error = std::current_exception();
  }
  for (int t = 1; t < count; ++t) {
    Worker& w = *workers_[t - 1];
    // Spinning first, then asleep on the flag, so that on a machine with more runnable threads
    // than processors the worker runs instead of this thread. Beside two busy processes on two
    // cores, 20000 passes of two tasks took 3.1 s with a yield after the spin instead (a yield
    // hands the processor to the busy process for its slice, where a wake-up preempts it),
    // and 0.03 s so; libgomp 0.27 s and 19 s in two runs. Spinning on, a test of 20000 passes
    // took 72 s in a parallel test suite.
    for (int k = 0; w.done.load(std::memory_order_acquire) != w.want; ++k) {
      if (k < (crowded ? 64 : kCallerSpins)) {
        relax();
        continue;
      }
      w.awaited.store(true, std::memory_order_seq_cst);
      for (long d; (d = w.done.load(std::memory_order_seq_cst)) != w.want;) w.done.wait(d, std::memory_order_seq_cst);
      w.awaited.store(false, std::memory_order_relaxed);
    }
    if (!error && w.error) error = w.error;
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace densa::inline common
