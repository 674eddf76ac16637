#include "engine/screen/worker_pool.hpp"

#include <gtest/gtest.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace mountscreen::screen {
namespace {

TEST(WorkerPool, EveryIndexRunsOnce) {
  for (const std::size_t n : {0U, 1U, 2U, 3U, 7U, 33U}) {
    std::vector<std::atomic<int>> runs(n);
    run_parallel(n, [&](std::size_t i) { runs[i]++; });
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(runs[i].load(), 1) << n << " tasks, index " << i;
  }
}

// Called by each of `n` tasks: counts it in and waits until all `n` have come, which
// ends only if they run at the same time. False after 10 s without them (a time limit
// turns a sequential pool into a failure rather than a hang).
bool meet(std::atomic<std::size_t>& started, std::size_t n) {
  ++started;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (started.load() < n) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::yield();
  }
  return true;
}

TEST(WorkerPool, TasksRunSideBySideOnTheirOwnThreads) {
  // Each task waits until all three have started: that ends only if they run at the
  // same time, on three threads (the caller's for index 0). A time limit turns a
  // sequential pool into a failure rather than a hang.
  constexpr std::size_t kTasks = 3;
  std::atomic<std::size_t> started{0};
  std::atomic<bool> all_met{true};
  std::vector<std::thread::id> ids(kTasks);
  const auto caller = std::this_thread::get_id();
  run_parallel(kTasks, [&](std::size_t i) {
    ids[i] = std::this_thread::get_id();
    if (!meet(started, kTasks)) all_met = false;
  });
  EXPECT_TRUE(all_met.load());
  EXPECT_EQ(ids[0], caller);
  EXPECT_EQ(std::set<std::thread::id>(ids.begin(), ids.end()).size(), kTasks);
}

TEST(WorkerPool, TheFirstFailureByIndexIsRethrownAndThePoolStaysUsable) {
  for (int round = 0; round < 3; ++round) {
    std::atomic<int> ran{0};
    try {
      run_parallel(8, [&](std::size_t i) {
        ++ran;
        if (i == 5 || i == 2 || i == 7) throw std::runtime_error(std::to_string(i));
      });
      ADD_FAILURE() << "nothing thrown";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "2");
    }
    EXPECT_EQ(ran.load(), 8);  // the others still ran to their end
  }
  std::atomic<int> after{0};
  run_parallel(4, [&](std::size_t) { ++after; });
  EXPECT_EQ(after.load(), 4);
}

TEST(WorkerPool, CallsFromSeveralThreadsTakeTurns) {
  std::atomic<long> total{0};
  std::vector<std::thread> callers;
  start_workers();
  for (int c = 0; c < 3; ++c) {
    callers.emplace_back([&] {
      for (int k = 0; k < 50; ++k)
        run_parallel(4, [&](std::size_t i) { total += static_cast<long>(i) + 1; });
    });
  }
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(total.load(), 3L * 50 * (1 + 2 + 3 + 4));
}

// The CPUs the calling thread may run on.
std::set<int> allowed_cpus() {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  EXPECT_EQ(sched_getaffinity(0, sizeof mask, &mask), 0);
  std::set<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &mask)) cpus.insert(c);
  }
  return cpus;
}

void allow_only(const std::set<int>& cpus) {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  for (const int c : cpus) CPU_SET(c, &mask);
  ASSERT_EQ(sched_setaffinity(0, sizeof mask, &mask), 0);
}

// Each task's allowed CPUs, as the task itself sees them. The tasks meet, so that each
// runs on a thread of its own: a task left untaken by a slow pool thread would
// otherwise run on the caller's, on the caller's CPU.
std::vector<std::set<int>> task_cpus(std::size_t n) {
  std::vector<std::set<int>> seen(n);
  std::atomic<std::size_t> started{0};
  std::atomic<bool> all_met{true};
  run_parallel(n, [&](std::size_t i) {
    seen[i] = allowed_cpus();
    if (!meet(started, n)) all_met = false;
  });
  EXPECT_TRUE(all_met.load()) << n << " tasks did not run side by side";
  return seen;
}

TEST(WorkerPool, EachTaskHasACpuOfItsOwnWhenThereAreEnough) {
  const std::set<int> before = allowed_cpus();
  if (before.size() < 2) GTEST_SKIP() << "one CPU: nothing to place";
  for (std::size_t n = 2; n <= std::min<std::size_t>(before.size(), 4); ++n) {
    const std::vector<std::set<int>> seen = task_cpus(n);
    std::set<int> used;
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(seen[i].size(), 1U) << "task " << i << " of " << n;
      EXPECT_TRUE(before.count(*seen[i].begin())) << "task " << i << " outside the caller's CPUs";
      used.insert(*seen[i].begin());
    }
    EXPECT_EQ(used.size(), n) << "two tasks shared a CPU";
    EXPECT_EQ(allowed_cpus(), before) << "the caller's mask was not given back";
  }
}

TEST(WorkerPool, TasksRunWhereTheCallerMayWhenCpusAreTooFew) {
  const std::set<int> before = allowed_cpus();
  if (before.size() < 2) GTEST_SKIP() << "one CPU: nothing to place";
  task_cpus(2);  // pins the pool thread, as a scan would
  // More tasks than CPUs: none is pinned, and the pool threads leave their old CPU.
  for (const std::set<int>& s : task_cpus(before.size() + 1)) EXPECT_EQ(s, before);
  // A caller allowed one CPU: its tasks are allowed that CPU, and only it.
  const std::set<int> one{*before.rbegin()};
  allow_only(one);
  for (const std::set<int>& s : task_cpus(2)) EXPECT_EQ(s, one);
  EXPECT_EQ(allowed_cpus(), one);
  allow_only(before);
}

}  // namespace
}  // namespace mountscreen::screen
