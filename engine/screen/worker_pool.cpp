#include "engine/screen/worker_pool.hpp"

#include <sched.h>

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace mountscreen::screen {

namespace {

// Touches the first 64 KiB of the calling thread's stack, so that a scan's deep calls
// (decompression, evaluation) find those pages mapped.
__attribute__((noinline)) void warm_stack() {
  volatile unsigned char page[64 * 1024];
  for (std::size_t i = 0; i < sizeof(page); i += 4096) page[i] = 0;
}

// Where one run's tasks execute. When the caller may use at least as many CPUs as the
// run has tasks, each task has a CPU of its own for the run: task 0 the one the caller
// is on, task i the i-th other CPU it may use; the caller is pinned to its CPU until
// the placement ends, then given back its mask. Otherwise (fewer CPUs, a failed
// affinity call) every task may run wherever the caller may. Best effort: a failed
// call changes only where tasks run, never what they compute.
class Placement {
 public:
  explicit Placement(std::size_t n) {
    CPU_ZERO(&caller_mask_);
    known_ = ::sched_getaffinity(0, sizeof caller_mask_, &caller_mask_) == 0;
    if (!known_ || n < 2 || static_cast<std::size_t>(CPU_COUNT(&caller_mask_)) < n) return;
    const int here = ::sched_getcpu();
    if (here < 0 || here >= CPU_SETSIZE || !CPU_ISSET(here, &caller_mask_)) return;
    cpus_.push_back(here);
    for (int c = 0; c < CPU_SETSIZE && cpus_.size() < n; ++c) {
      if (c != here && CPU_ISSET(c, &caller_mask_)) cpus_.push_back(c);
    }
    const cpu_set_t mine = only(here);
    pinned_ = ::sched_setaffinity(0, sizeof mine, &mine) == 0;
    if (!pinned_) cpus_.clear();
  }
  ~Placement() {
    if (pinned_) ::sched_setaffinity(0, sizeof caller_mask_, &caller_mask_);
  }
  Placement(const Placement&) = delete;
  Placement& operator=(const Placement&) = delete;

  // Moves the calling pool thread to where task `i` runs (a pool thread may still be
  // pinned by an earlier run).
  void enter(std::size_t i) const {
    if (!known_) return;
    const cpu_set_t mask = i < cpus_.size() ? only(cpus_[i]) : caller_mask_;
    ::sched_setaffinity(0, sizeof mask, &mask);
  }

 private:
  static cpu_set_t only(int cpu) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    return one;
  }

  cpu_set_t caller_mask_;
  bool known_ = false;
  bool pinned_ = false;
  std::vector<int> cpus_;  // by task index; empty: no task is pinned
};

class Pool {
 public:
  // Never destroyed: its threads wait for work until the process ends. Ending them at
  // exit (wake each, join it) took 0.4 ms of every run, a wake-up on another CPU and
  // a wait for it, and freed nothing the end of the process does not.
  static Pool& instance() {
    static Pool* const pool = new Pool;
    return *pool;
  }

  void start(std::size_t threads) {
    const std::lock_guard turn(turn_);
    grow(threads);
  }

  void run(std::size_t n, const std::function<void(std::size_t)>& task) {
    const std::lock_guard turn(turn_);
    grow(n - 1);
    const Placement placement(n);
    {
      const std::lock_guard lock(mutex_);
      placement_ = &placement;
      task_ = &task;
      n_ = n;
      next_ = 1;
      errors_.assign(n, nullptr);
    }
    wake_.notify_all();
    try {
      task(0);
    } catch (...) {
      const std::lock_guard lock(mutex_);
      errors_[0] = std::current_exception();
    }
    std::unique_lock lock(mutex_);
    // Indices no pool thread has taken yet run here: a pool thread slow to wake
    // delays nothing.
    while (next_ < n_) take(lock, false);
    done_.wait(lock, [&] { return running_ == 0; });
    task_ = nullptr;
    placement_ = nullptr;
    for (const std::exception_ptr& e : errors_) {
      if (e) {
        const std::exception_ptr first = e;
        lock.unlock();
        std::rethrow_exception(first);
      }
    }
  }

 private:
  Pool() = default;

  // With turn_ held: at least `threads` pool threads.
  void grow(std::size_t threads) {
    while (threads_.size() < threads) {
      threads_.emplace_back([this] {
        warm_stack();
        loop();
      });
    }
  }

  // With `lock` held and next_ < n_: runs the next index, unlocked meanwhile; a pool
  // thread first moves to where that index runs (the caller is placed already).
  void take(std::unique_lock<std::mutex>& lock, bool pool_thread) {
    const std::size_t i = next_++;
    ++running_;
    const auto* task = task_;
    const Placement* placement = placement_;
    lock.unlock();
    if (pool_thread) placement->enter(i);
    std::exception_ptr error;
    try {
      (*task)(i);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error) errors_[i] = error;
    if (--running_ == 0 && next_ >= n_) done_.notify_all();
  }

  void loop() {
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return task_ != nullptr && next_ < n_; });
      take(lock, true);
    }
  }

  std::mutex turn_;  // one run (or start) at a time
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> threads_;
  const std::function<void(std::size_t)>* task_ = nullptr;
  const Placement* placement_ = nullptr;  // the current run's, with task_
  std::size_t n_ = 0, next_ = 0, running_ = 0;
  std::vector<std::exception_ptr> errors_;
};

}  // namespace

void start_workers() {
  const unsigned hw = std::max(1U, std::thread::hardware_concurrency());
  Pool::instance().start(hw - 1);
}

void run_parallel(std::size_t n, const std::function<void(std::size_t)>& task) {
  if (n == 0) return;
  if (n == 1) {
    task(0);
    return;
  }
  Pool::instance().run(n, task);
}

}  // namespace mountscreen::screen
