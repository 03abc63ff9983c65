// The engine's team of threads (dem/common/team.hpp): every task once, on the threads it says,
// its workers' writes visible to the caller, exceptions carried back, nesting and sleep.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <chrono>
#include <numeric>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "dem/common/parallel.hpp"
#include "dem/common/team.hpp"

using densa::Team;

TEST_CASE("team: each task once, task 0 on the caller, the others each on a worker of its own") {
  const auto caller = std::this_thread::get_id();
  std::vector<std::thread::id> first(4), again(4);
  std::vector<int> runs(4, 0);
  Team::mine().run(4, [&](int t) {
    first[t] = std::this_thread::get_id();
    ++runs[t];
  });
  Team::mine().run(4, [&](int t) {
    again[t] = std::this_thread::get_id();
    ++runs[t];
  });
  CHECK(runs == std::vector<int>{2, 2, 2, 2});
  CHECK(first[0] == caller);
  CHECK(std::set<std::thread::id>(first.begin(), first.end()).size() == 4);
  CHECK(first == again);  // a task's share stays on one thread, pass after pass
}

TEST_CASE("team: the workers' writes are the caller's to read when run returns, pass after pass") {
  // Each pass every task writes its slot once; the caller's sum is the closed form, with no
  // atomics in the tasks (the hand-over has to order them).
  std::vector<long> slot(3, 0);
  long total = 0;
  const long passes = 20000;
  for (long k = 1; k <= passes; ++k) {
    Team::mine().run(3, [&](int t) { slot[t] = k * (t + 1); });
    total += slot[0] + slot[1] + slot[2];
  }
  CHECK(total == 6 * passes * (passes + 1) / 2);
}

TEST_CASE("team: a task's exception comes back to the caller once every task is done") {
  std::atomic<int> finished{0};
  auto pass = [&] {
    Team::mine().run(3, [&](int t) {
      if (t == 2) throw std::runtime_error("task 2 failed");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      ++finished;
    });
  };
  CHECK_THROWS_WITH(pass(), "task 2 failed");
  CHECK(finished == 2);  // the others ran to their end before run returned
  std::vector<int> seen(3, 0);
  Team::mine().run(3, [&](int t) { seen[t] = 1; });  // the team still works
  CHECK(seen == std::vector<int>{1, 1, 1});
}

TEST_CASE("team: a pass inside a task runs its tasks in order on that task's thread") {
  std::vector<std::vector<int>> order(2);
  std::vector<bool> same_thread(2, true);
  Team::mine().run(2, [&](int t) {
    const auto me = std::this_thread::get_id();
    densa::run_team(3, [&](int u) {
      order[t].push_back(u);
      if (std::this_thread::get_id() != me) same_thread[t] = false;
    });
  });
  CHECK(order[0] == std::vector<int>{0, 1, 2});
  CHECK(order[1] == std::vector<int>{0, 1, 2});
  CHECK(same_thread == std::vector<bool>{true, true});
}

TEST_CASE("team: workers asleep after a long pause wake for the next pass") {
  std::vector<int> seen(2, 0);
  Team::mine().run(2, [&](int t) { seen[t] = 1; });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // far past the spin
  Team::mine().run(2, [&](int t) { seen[t] += 1; });
  CHECK(seen == std::vector<int>{2, 2});
}

TEST_CASE("team: one team per calling thread, so two callers at once each get all their tasks") {
  auto job = [](long& out) {
    std::vector<long> part(2, 0);
    for (int k = 0; k < 2000; ++k)
      densa::for_static_chunks(2, 1000, [&](int t, std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) part[t] += static_cast<long>(i);
      });
    out = part[0] + part[1];
  };
  long a = 0, b = 0;
  std::thread one(job, std::ref(a)), two(job, std::ref(b));
  one.join();
  two.join();
  CHECK(a == 2000L * 999 * 1000 / 2);
  CHECK(b == a);
}

TEST_CASE("team: a forked child runs its passes on workers of its own") {
  // A child of fork has only the forking thread: the parent's workers are not there (a pool of
  // processes forked by Python's multiprocessing, say). The child must not wait for them.
  std::vector<int> seen(2, 0);
  Team::mine().run(2, [&](int t) { seen[t] = 1; });  // the parent's worker exists
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    alarm(20);  // a hang ends the child by SIGALRM, which the parent reports
    std::vector<long> part(2, 0);
    for (int k = 0; k < 100; ++k) Team::mine().run(2, [&](int t) { part[t] += t + 1; });
    _exit(part[0] == 100 && part[1] == 200 ? 0 : 1);
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  INFO("child status " << status << (WIFSIGNALED(status) ? " (killed by a signal: it hung)" : ""));
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  Team::mine().run(2, [&](int t) { seen[t] += 1; });  // the parent's team is untouched
  CHECK(seen == std::vector<int>{2, 2});
}
