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
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace mountscreen::exec {

namespace {

bool has_token(const std::string& list, const std::string& token) {
  std::istringstream in(list);
  for (std::string t; std::getline(in, t, ',');) {
    if (t == token) return true;
  }
  return false;
}

// A path of /proc/self/mountinfo, where the kernel writes a space, tab, newline or
// backslash as \ooo (octal).
std::string unescape(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool octal = s[i] == '\\' && i + 3 < s.size() &&
                       std::all_of(s.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                                   s.begin() + static_cast<std::ptrdiff_t>(i) + 4,
                                   [](char c) { return c >= '0' && c <= '7'; });
    if (octal) {
      out += static_cast<char>((s[i + 1] - '0') * 64 + (s[i + 2] - '0') * 8 + (s[i + 3] - '0'));
      i += 3;
    } else {
      out += s[i];
    }
  }
  return out;
}

// The directory of this process's own group in a cgroup hierarchy, and the mount
// point that directory lies under. `controller` names a v1 hierarchy ("cpu"); empty,
// the v2 (unified) one. The process's path (/proc/self/cgroup) is relative to the
// hierarchy's root, and a mount may show only a subtree of it (a container's own group
// mounted as the root, /proc/self/mountinfo field 4): the directory is the mount point
// plus what the path has below that subtree.
struct OwnGroup {
  std::string mount;
  std::string dir;  // mount, or below it
};

std::optional<OwnGroup> own_group(const std::string& controller, const std::string& proc_cgroup,
                                  const std::string& mountinfo) {
  std::optional<std::string> path;
  std::ifstream groups(proc_cgroup);
  for (std::string line; std::getline(groups, line);) {
    const auto a = line.find(':');
    const auto b = a == std::string::npos ? a : line.find(':', a + 1);
    if (b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1);
    if (controller.empty() ? controllers.empty() : has_token(controllers, controller)) {
      path = line.substr(b + 1);
      break;
    }
  }
  if (!path) return std::nullopt;
  std::ifstream mounts(mountinfo);
  for (std::string line; std::getline(mounts, line);) {
    const auto dash = line.find(" - ");
    if (dash == std::string::npos) continue;
    std::istringstream before(line.substr(0, dash)), after(line.substr(dash + 3));
    std::string id, parent, device, root, point, type, source, options;
    if (!(before >> id >> parent >> device >> root >> point) ||
        !(after >> type >> source >> options))
      continue;
    if (controller.empty() ? type != "cgroup2"
                           : type != "cgroup" || !has_token(options, controller))
      continue;
    root = unescape(root);
    OwnGroup g{unescape(point), {}};
    std::string below;  // what the process's path has below the mount's root
    if (root == "/") {
      below = *path;
    } else if (path->rfind(root, 0) == 0 &&
               (path->size() == root.size() || (*path)[root.size()] == '/')) {
      below = path->substr(root.size());
    }
    while (!below.empty() && below.back() == '/') below.pop_back();
    if (g.mount == "/") g.mount.clear();  // a hierarchy mounted at / (never in practice)
    g.dir = g.mount + below;
    return g;
  }
  return std::nullopt;
}

// The tightest CPU limit on the process's own group and every group above it up to the
// mount: each level's quota applies. `quota_at(dir)` reads one level's, if it has one.
template <class QuotaAt>
std::optional<int> tightest(const OwnGroup& g, QuotaAt quota_at) {
  std::optional<int> best;
  for (std::string dir = g.dir;;) {
    if (const std::optional<int> q = quota_at(dir)) best = best ? std::min(*best, *q) : q;
    if (dir.size() <= g.mount.size()) break;
    dir.resize(dir.find_last_of('/'));
  }
  return best;
}

int cpus_of(double quota, double period) {
  return std::max(1, static_cast<int>(std::ceil(quota / period)));
}

// cgroup v2: `QUOTA PERIOD` in cpu.max ("max": no limit).
std::optional<int> cgroup_v2_cpus(const std::string& proc_cgroup, const std::string& mountinfo) {
  const auto g = own_group("", proc_cgroup, mountinfo);
  if (!g) return std::nullopt;
  return tightest(*g, [](const std::string& dir) -> std::optional<int> {
    std::ifstream f(dir + "/cpu.max");
    std::string quota;
    double period = 0;
    if (f >> quota >> period && quota != "max" && period > 0)
      return cpus_of(std::stod(quota), period);
    return std::nullopt;
  });
}

// cgroup v1: cpu.cfs_quota_us (-1: no limit) over cpu.cfs_period_us.
std::optional<int> cgroup_v1_cpus(const std::string& proc_cgroup, const std::string& mountinfo) {
  const auto g = own_group("cpu", proc_cgroup, mountinfo);
  if (!g) return std::nullopt;
  return tightest(*g, [](const std::string& dir) -> std::optional<int> {
    std::ifstream q(dir + "/cpu.cfs_quota_us");
    std::ifstream p(dir + "/cpu.cfs_period_us");
    double quota = 0, period = 0;
    if (q >> quota && p >> period && quota > 0 && period > 0) return cpus_of(quota, period);
    return std::nullopt;
  });
}

}  // namespace

std::optional<int> cgroup_cpu_quota(const std::string& proc_cgroup, const std::string& mountinfo) {
  const std::optional<int> v2 = cgroup_v2_cpus(proc_cgroup, mountinfo);
  const std::optional<int> v1 = cgroup_v1_cpus(proc_cgroup, mountinfo);
  if (v2 && v1) return std::min(*v2, *v1);
  return v2 ? v2 : v1;
}

int available_cpus() {
  int cpus = 0;
  cpu_set_t mask;
  CPU_ZERO(&mask);
  if (::sched_getaffinity(0, sizeof mask, &mask) == 0) cpus = CPU_COUNT(&mask);
  if (cpus <= 0) cpus = static_cast<int>(std::thread::hardware_concurrency());
  if (const auto q = cgroup_cpu_quota("/proc/self/cgroup", "/proc/self/mountinfo"))
    cpus = std::min(cpus, *q);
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

  const std::atomic<bool>* stop = nullptr;  // the executor's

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
    if (stop->load(std::memory_order_relaxed)) {
      stop_at = next;  // start nothing more
      break;
    }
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
  throw_if_stopped();
  if (threads_ == 1 || n == 1 || t_running_in == pool_.get()) {
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) throw_if_stopped();
      fn(i);  // the first exception ends the loop
    }
    return;
  }
  Pool& p = *pool_;
  const std::lock_guard turn(p.turn);
  std::unique_lock lock(p.mutex);
  const std::size_t helpers = std::min<std::size_t>(static_cast<std::size_t>(threads_) - 1, n - 1);
  while (p.threads.size() < helpers) p.threads.emplace_back([&p] { p.thread_main(); });
  p.fn = &fn;
  p.stop = &stop_;
  p.next = 0;
  p.stop_at = n;
  p.failed_index = std::numeric_limits<std::size_t>::max();
  p.failure = nullptr;
  p.work.notify_all();
  p.run_indices(lock);
  p.done.wait(lock, [&] { return p.running == 0; });
  p.fn = nullptr;
  const std::exception_ptr failure = std::exchange(p.failure, nullptr);
  const bool cut_short = p.next < n;
  lock.unlock();
  if (failure) std::rethrow_exception(failure);
  if (cut_short) throw Cancelled();
}

}  // namespace mountscreen::exec
