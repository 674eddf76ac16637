#include "engine/exec/executor.hpp"

#include <sched.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace mountscreen::exec {

namespace {

// CPUs allowed by the cgroup's quota ("max" or absent: no limit). cgroup v2 states
// `QUOTA PERIOD` in cpu.max at every level of the hierarchy: the tightest counts.
std::optional<int> cgroup_v2_cpus() {
  std::ifstream self("/proc/self/cgroup");
  std::string line, path;
  while (std::getline(self, line)) {
    if (line.rfind("0::", 0) == 0) path = line.substr(3);
  }
  if (path.empty()) return std::nullopt;
  std::optional<int> best;
  for (;;) {
    std::ifstream f("/sys/fs/cgroup" + path + "/cpu.max");
    std::string quota;
    double period = 0;
    if (f >> quota >> period && quota != "max" && period > 0) {
      const int cpus = std::max(1, static_cast<int>(std::ceil(std::stod(quota) / period)));
      best = best ? std::min(*best, cpus) : cpus;
    }
    if (path.empty() || path == "/") break;
    const auto slash = path.find_last_of('/');
    path = slash == 0 || slash == std::string::npos ? "/" : path.substr(0, slash);
  }
  return best;
}

// cgroup v1: cpu.cfs_quota_us (-1: no limit) over cpu.cfs_period_us, as a container
// sees its own group mounted at the controller's root.
std::optional<int> cgroup_v1_cpus() {
  for (const char* dir : {"/sys/fs/cgroup/cpu,cpuacct", "/sys/fs/cgroup/cpu"}) {
    std::ifstream q(std::string(dir) + "/cpu.cfs_quota_us");
    std::ifstream p(std::string(dir) + "/cpu.cfs_period_us");
    double quota = 0, period = 0;
    if (q >> quota && p >> period && quota > 0 && period > 0) {
      return std::max(1, static_cast<int>(std::ceil(quota / period)));
    }
  }
  return std::nullopt;
}

}  // namespace

int available_cpus() {
  int cpus = 0;
  cpu_set_t mask;
  CPU_ZERO(&mask);
  if (::sched_getaffinity(0, sizeof mask, &mask) == 0) cpus = CPU_COUNT(&mask);
  if (cpus <= 0) cpus = static_cast<int>(std::thread::hardware_concurrency());
  if (const auto q = cgroup_v2_cpus()) cpus = std::min(cpus, *q);
  if (const auto q = cgroup_v1_cpus()) cpus = std::min(cpus, *q);
  return std::max(cpus, 1);
}

struct Executor::Pool {
  std::mutex turn;  // outside callers take turns
  std::mutex mutex;
  std::condition_variable work, done;
  std::vector<std::thread> threads;
  bool shutting_down = false;
  // The current call: indices [next, stop_at) are still to start.
  const std::function<void(std::size_t)>* fn = nullptr;
  std::size_t next = 0, stop_at = 0, running = 0;
  std::size_t failed_index = std::numeric_limits<std::size_t>::max();
  std::exception_ptr failure;

  // With `lock` held: starts indices until none is left, then returns (still locked).
  void run_indices(std::unique_lock<std::mutex>& lock);
  void thread_main();
};

namespace {
// The pool whose task the current thread is running, if any: a nested call runs inline.
thread_local const void* t_running_in = nullptr;
}  // namespace

void Executor::Pool::run_indices(std::unique_lock<std::mutex>& lock) {
  const void* const outer = t_running_in;
  t_running_in = this;
  while (fn != nullptr && next < stop_at) {
    const std::size_t i = next++;
    ++running;
    const auto* task = fn;
    lock.unlock();
    std::exception_ptr error;
    try {
      (*task)(i);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error) {
      stop_at = std::min(stop_at, next);  // start nothing more
      if (i < failed_index) {
        failed_index = i;
        failure = error;
      }
    }
    if (--running == 0 && next >= stop_at) done.notify_all();
  }
  t_running_in = outer;
}

void Executor::Pool::thread_main() {
  std::unique_lock lock(mutex);
  for (;;) {
    work.wait(lock, [&] { return shutting_down || (fn != nullptr && next < stop_at); });
    if (shutting_down) return;
    run_indices(lock);
  }
}

Executor::Executor(int threads)
    : threads_(threads > 0 ? threads : available_cpus()), pool_(std::make_unique<Pool>()) {}

Executor::~Executor() {
  {
    const std::lock_guard lock(pool_->mutex);
    pool_->shutting_down = true;
  }
  pool_->work.notify_all();
  for (std::thread& t : pool_->threads) t.join();
}

void Executor::parallel_for(std::size_t n, const std::function<void(std::size_t)>& fn) {
  if (n == 0) return;
  if (threads_ == 1 || n == 1 || t_running_in == pool_.get()) {
    for (std::size_t i = 0; i < n; ++i) fn(i);  // the first exception ends the loop
    return;
  }
  Pool& p = *pool_;
  const std::lock_guard turn(p.turn);
  std::unique_lock lock(p.mutex);
  const std::size_t helpers = std::min<std::size_t>(static_cast<std::size_t>(threads_) - 1, n - 1);
  while (p.threads.size() < helpers) p.threads.emplace_back([&p] { p.thread_main(); });
  p.fn = &fn;
  p.next = 0;
  p.stop_at = n;
  p.failed_index = std::numeric_limits<std::size_t>::max();
  p.failure = nullptr;
  p.work.notify_all();
  p.run_indices(lock);
  p.done.wait(lock, [&] { return p.running == 0; });
  p.fn = nullptr;
  const std::exception_ptr failure = std::exchange(p.failure, nullptr);
  lock.unlock();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace mountscreen::exec
