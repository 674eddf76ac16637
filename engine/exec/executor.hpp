// The threads a run computes on. One Executor is owned by whoever runs work -- the
// command line makes one per command, a library user or the Python module its own --
// and every parallel loop of that run (Parquet reading and writing, generation, the
// screening scan, the thresholds) asks it for its parallelism. Nothing here is
// process-wide: no static pool, no CPU pinning, no allocator tuning.
//
// Contract of parallel_for(n, fn):
//   - fn(i) runs exactly once for every i in [0, n) that is started; indices are
//     started in increasing order, on at most threads() threads at once, the calling
//     thread being one of them (so threads() == 1 runs everything on the caller, in
//     order, with no thread created);
//   - it returns when every started index has ended;
//   - first-error rule: when fn throws, no index after it is started any more, and
//     once the started ones have ended the exception of the smallest failing index is
//     rethrown (every index before it was started and ran to its end);
//   - a call from inside fn (nested, on any thread of this executor) runs its indices
//     inline on that thread, in order, with the same error rule: it never deadlocks;
//   - calls from different outside threads take turns.
// Tasks may wait for each other only when the work they wait for can be done by
// whichever task runs: a task must not count on another index running at the same
// time (with one thread they run one after the other).
//
// Cancellation (the Python module's Ctrl-C): request_stop(), from any thread at any
// time, is the one path. From then on parallel_for starts no index more and, once the
// started ones have ended, throws Cancelled (unless one of them failed first: the
// first-error rule); a call made after it throws Cancelled at once. A task that runs
// long polls stop_requested() and ends by throwing Cancelled. It stays requested.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace mountscreen::exec {

// The CPUs this process may run on: the size of its affinity mask (taskset, cpusets,
// `mpirun --bind-to core`, `srun --cpu-bind`), lowered to the tightest CPU quota of
// its own cgroup and the groups above it (cgroup v2 cpu.max, or v1 cpu.cfs_quota_us /
// cpu.cfs_period_us, rounded up; found through /proc/self/cgroup and
// /proc/self/mountinfo). At least 1.
int available_cpus();

// The tightest CPU quota, in whole CPUs rounded up, on the group that `proc_cgroup` (a
// file in the format of /proc/self/cgroup) names and on every group above it, in the
// cgroup v2 and v1 hierarchies that `mountinfo` (the format of /proc/self/mountinfo)
// shows mounted; nullopt when no quota applies. available_cpus() reads the process's
// own two files.
std::optional<int> cgroup_cpu_quota(const std::string& proc_cgroup, const std::string& mountinfo);

// Thrown where a run stops because its executor's stop was requested.
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};

class Executor {
 public:
  // threads <= 0: available_cpus(). The threads other than the caller are created on
  // the first parallel_for that needs them and joined by the destructor.
  explicit Executor(int threads = 0);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  [[nodiscard]] int threads() const noexcept { return threads_; }

  void parallel_for(std::size_t n, const std::function<void(std::size_t)>& fn);

  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool stop_requested() const noexcept {
    return stop_.load(std::memory_order_relaxed);
  }
  // Throws Cancelled when the stop was requested: for the loops of long tasks.
  void throw_if_stopped() const {
    if (stop_requested()) throw Cancelled();
  }

 private:
  struct Pool;
  int threads_;
  std::atomic<bool> stop_{false};
  std::unique_ptr<Pool> pool_;
};

}  // namespace mountscreen::exec
