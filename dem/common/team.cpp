#include "dem/common/team.hpp"

#include <chrono>
#include <thread>

namespace densa::inline common {
namespace {

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// How long an idle worker spins before it sleeps: longer than the serial work between two of
// a run's passes (a step's bookkeeping, an output point), short enough not to hold a core
// that another process could use (libgomp's default spin is of the same order).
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
  alignas(64) std::atomic<long> done{0};
  std::exception_ptr error;
  alignas(64) std::thread thread;

  static constexpr long kQuit = -1;

  void loop() {
    long seen = 0;
    while (true) {
      long g = go.load(std::memory_order_acquire);
      if (g == seen) {
        const auto until = std::chrono::steady_clock::now() + kSpin;
        for (int k = 1; (g = go.load(std::memory_order_acquire)) == seen; ++k) {
          relax();
          if (k % 256 == 0 && std::chrono::steady_clock::now() > until) {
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
      try {
        call_task(call, task, t);
      } catch (...) {
        error = std::current_exception();
      }
      done.store(g, std::memory_order_release);
    }
  }
};

Team& Team::mine() {
  thread_local Team team;
  return team;
}

Team::~Team() {
  for (auto& w : workers_) {
    w->go.store(Worker::kQuit, std::memory_order_seq_cst);
    w->go.notify_one();
    w->thread.join();
  }
}

void Team::grow(int workers) {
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
  for (int t = 1; t < count; ++t) {
    Worker& w = *workers_[t - 1];
    w.call = call;
    w.task = task;
    w.t = t;
    w.error = nullptr;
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
    while (w.done.load(std::memory_order_acquire) != w.want) relax();
    if (!error && w.error) error = w.error;
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace densa::inline common
