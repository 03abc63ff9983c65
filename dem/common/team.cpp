#include "dem/common/team.hpp"

#include <linux/futex.h>
#include <pthread.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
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
// that another process could use (libgomp's default spin is of the same order). The caller
// waits as long for a worker's end, far longer than the force pass's threads end apart (2 us
// at 4000 spheres).
constexpr auto kSpin = std::chrono::microseconds(300);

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

// A pass number one thread sets and another waits on, spinning at first and then asleep on a
// futex: `asleep` tells the setter to wake the waiter (both sequentially consistent, so one of
// the two sees the other's store). Not std::atomic::wait: libstdc++'s yields the processor
// four times before it sleeps, and each yield hands it to a busy process for its slice (three
// tasks on two processors beside two busy processes, 20000 passes: 1.8 to over 25 s so,
// 0.4-3.3 s with the futex, 1.0-2.6 s for libgomp; bench/README.md).
struct Flag {
  std::atomic<std::uint32_t> value{0};
  std::atomic<bool> asleep{false};

  std::uint32_t* word() { return reinterpret_cast<std::uint32_t*>(&value); }
  void set(std::uint32_t v) {
    value.store(v, std::memory_order_seq_cst);
    if (asleep.load(std::memory_order_seq_cst)) syscall(SYS_futex, word(), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);
  }
  // The value once it differs from `old`: spinning for `spin`, then asleep.
  std::uint32_t await_change(std::uint32_t old, std::chrono::nanoseconds spin) {
    std::uint32_t v = value.load(std::memory_order_acquire);
    if (v != old) return v;
    const auto until = std::chrono::steady_clock::now() + spin;
    for (int k = 1; (v = value.load(std::memory_order_acquire)) == old; ++k) {
      cpu_relax();
      if (k % 64 == 0 && std::chrono::steady_clock::now() > until) {
        asleep.store(true, std::memory_order_seq_cst);
        // FUTEX_WAIT sleeps only while the word still holds `old`: no wake-up is lost.
        while ((v = value.load(std::memory_order_seq_cst)) == old)
          syscall(SYS_futex, word(), FUTEX_WAIT_PRIVATE, old, nullptr, nullptr, 0);
        asleep.store(false, std::memory_order_relaxed);
        break;
      }
    }
    return v;
  }
};
static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
              std::atomic<std::uint32_t>::is_always_lock_free);

}  // namespace

// A worker's flags on lines of their own: `go` and the pass it starts are written by the
// caller and read by the worker, `done` the other way.
struct Team::Worker {
  alignas(64) Flag go;
  void (*call)(void*, int) = nullptr;
  void* task = nullptr;
  int t = 0;
  std::uint32_t want = 0;  // the caller's: the pass it waits for (passes wrap round: only compared)
  std::chrono::nanoseconds spin = kSpin;  // how long to spin after this pass before sleeping
  std::atomic<bool> quit{false};          // set before the last `go`: the team is going
  alignas(64) Flag done;
  std::exception_ptr error;
  alignas(64) std::thread thread;

  void loop() {
    std::uint32_t seen = 0;
    std::chrono::nanoseconds spin_now = kSpin;  // the last pass's `spin`, read with its `go`
    while (true) {
      const std::uint32_t g = go.await_change(seen, spin_now);
      if (quit.load(std::memory_order_acquire)) return;
      seen = g;
      spin_now = spin;  // the caller writes it for the next pass once `done` is set
      try {
        call_task(call, task, t);
      } catch (...) {
        error = std::current_exception();
      }
      done.set(g);
    }
  }
};

Team& Team::mine() {
  thread_local Team team;
  return team;
}

Team::~Team() {
  if (leave_parents_workers()) return;
  for (auto& w : workers_) {
    w->quit.store(true, std::memory_order_release);
    w->go.set(w->go.value.load(std::memory_order_relaxed) + 1);
    w->thread.join();
  }
}

bool Team::leave_parents_workers() {
  const long now = forks.load(std::memory_order_relaxed);
  if (forks_ == now) return false;
  for (auto& w : workers_) (void)w.release();  // their threads are the parent's: left, not joined
  workers_.clear();
  forks_ = now;
  return true;
}

void Team::grow(int workers) {
  if (processors_ == 0) {  // the processors this thread may run on
    cpu_set_t set;
    processors_ = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 1;
  }
  leave_parents_workers();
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
  // How long each thread spins before it sleeps. More tasks than processors: a spinning thread
  // holds a processor that a task waits for, so every thread sleeps almost at once (as libgomp
  // throttles its spin; 20000 passes of three tasks on two processors took 9.9 s with the full
  // spin).
  const std::chrono::nanoseconds spin = count > processors_ ? std::chrono::nanoseconds(0) : kSpin;
  for (int t = 1; t < count; ++t) {
    Worker& w = *workers_[t - 1];
    w.call = call;
    w.task = task;
    w.t = t;
    w.error = nullptr;
    w.spin = spin;
    w.want = w.done.value.load(std::memory_order_relaxed) + 1;
    w.go.set(w.want);
  }
  std::exception_ptr error;
  try {
    call_task(call, task, 0);
  } catch (...) {
    error = std::current_exception();
  }
  for (int t = 1; t < count; ++t) {
    Worker& w = *workers_[t - 1];
    // Spinning first, then asleep on the flag (Flag), so that on a machine with more runnable
    // threads than processors the worker runs instead of this thread: spinning on, a test of
    // 20000 passes took 72 s in a parallel test suite.
    w.done.await_change(w.want - 1, spin);
    if (!error && w.error) error = w.error;
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace densa::inline common
