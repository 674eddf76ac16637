#include "engine/exec/executor.hpp"

#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "tests/support/files.hpp"

namespace mountscreen::exec {
namespace {

// Waits until `count` tasks have arrived (or 10 s): true when they all did, which
// proves that many ran at the same time.
bool meet(std::atomic<std::size_t>& arrived, std::size_t count) {
  ++arrived;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (arrived.load() < count) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::yield();
  }
  return true;
}

int affinity_count() {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  EXPECT_EQ(sched_getaffinity(0, sizeof mask, &mask), 0);
  return CPU_COUNT(&mask);
}

TEST(Executor, RunsEveryIndexOnceForAnyThreadCount) {
  for (const int threads : {1, 2, 3, 8}) {
    Executor ex(threads);
    EXPECT_EQ(ex.threads(), threads);
    for (const std::size_t n : {0UL, 1UL, 2UL, 7UL, 1000UL}) {
      std::vector<std::atomic<int>> runs(n);
      ex.parallel_for(n, [&](std::size_t i) { ++runs[i]; });
      for (std::size_t i = 0; i < n; ++i)
        ASSERT_EQ(runs[i].load(), 1)
            << "index " << i << " of " << n << ", " << threads << " threads";
    }
  }
}

TEST(Executor, OneThreadRunsOnTheCallerInOrder) {
  Executor ex(1);
  std::vector<std::size_t> order;
  const auto caller = std::this_thread::get_id();
  bool elsewhere = false;
  ex.parallel_for(5, [&](std::size_t i) {
    order.push_back(i);
    elsewhere |= std::this_thread::get_id() != caller;
  });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_FALSE(elsewhere);
}

TEST(Executor, TasksRunSideBySideUpToTheThreadCount) {
  Executor ex(3);
  std::atomic<std::size_t> arrived{0};
  std::atomic<bool> all_met{true};
  std::mutex m;
  std::set<std::thread::id> ids;
  ex.parallel_for(3, [&](std::size_t) {
    {
      const std::lock_guard lock(m);
      ids.insert(std::this_thread::get_id());
    }
    if (!meet(arrived, 3)) all_met = false;
  });
  EXPECT_TRUE(all_met.load());
  EXPECT_EQ(ids.size(), 3U);
}

TEST(Executor, RethrowsTheSmallestFailingIndex) {
  for (const int threads : {1, 2, 4}) {
    Executor ex(threads);
    try {
      ex.parallel_for(50, [&](std::size_t i) {
        if (i == 3 || i == 7 || i == 40) throw std::runtime_error(std::to_string(i));
      });
      ADD_FAILURE() << "no exception with " << threads << " threads";
    } catch (const std::runtime_error& e) {
      // Index 3 always starts (indices start in order, none before it fails) and is
      // the smallest failing index: whatever else failed, its error is the one seen.
      EXPECT_STREQ(e.what(), "3") << threads << " threads";
    }
    // The executor is usable after a failure.
    std::atomic<int> sum{0};
    ex.parallel_for(10, [&](std::size_t i) { sum += static_cast<int>(i); });
    EXPECT_EQ(sum.load(), 45);
  }
}

TEST(Executor, StartsNoIndexAfterAFailure) {
  Executor one(1);
  std::vector<std::size_t> ran;
  EXPECT_THROW(one.parallel_for(10,
                                [&](std::size_t i) {
                                  ran.push_back(i);
                                  if (i == 2) throw std::runtime_error("stop");
                                }),
               std::runtime_error);
  EXPECT_EQ(ran, (std::vector<std::size_t>{0, 1, 2}));

  // Several threads: index 0 fails at once, the others take 2 ms each; had every
  // index started, 1000 of them would have taken a second.
  Executor ex(2);
  std::atomic<int> started{0};
  EXPECT_THROW(ex.parallel_for(1000,
                               [&](std::size_t i) {
                                 ++started;
                                 if (i == 0) throw std::runtime_error("stop");
                                 std::this_thread::sleep_for(std::chrono::milliseconds(2));
                               }),
               std::runtime_error);
  EXPECT_LT(started.load(), 1000);
}

// request_stop() from a task (as the Python module's Ctrl-C watcher does from another
// thread): no index starts after it, the call throws Cancelled, and so does every
// later call, at once.
TEST(Executor, AStopRequestStartsNothingMoreAndThrowsCancelled) {
  for (const int threads : {1, 2, 3}) {
    Executor ex(threads);
    std::atomic<int> started{0};
    EXPECT_THROW(ex.parallel_for(1000,
                                 [&](std::size_t i) {
                                   ++started;
                                   if (i == 3) ex.request_stop();
                                   std::this_thread::sleep_for(std::chrono::milliseconds(1));
                                 }),
                 Cancelled)
        << threads;
    EXPECT_TRUE(ex.stop_requested());
    // Those already started when the request came end; nothing after them starts.
    EXPECT_GE(started.load(), 4) << threads;
    EXPECT_LE(started.load(), 3 + threads) << threads;
    bool ran = false;
    EXPECT_THROW(ex.parallel_for(5, [&](std::size_t) { ran = true; }), Cancelled);
    EXPECT_FALSE(ran);
    EXPECT_THROW(ex.throw_if_stopped(), Cancelled);
  }
}

// A stop requested after every index has started changes nothing: the call's work was
// done, and it returns (or rethrows a task's failure, the first-error rule).
TEST(Executor, AStopAfterTheLastStartIsNoCancellation) {
  Executor ex(2);
  std::atomic<int> ran{0};
  ex.parallel_for(2, [&](std::size_t i) {
    ++ran;
    if (i == 1) ex.request_stop();
  });
  EXPECT_EQ(ran.load(), 2);
  Executor other(2);
  EXPECT_THROW(other.parallel_for(2,
                                  [&](std::size_t i) {
                                    other.request_stop();
                                    if (i == 0) throw std::invalid_argument("first");
                                  }),
               std::invalid_argument);
}

TEST(Executor, NestedCallsRunInlineWithoutDeadlock) {
  Executor ex(2);
  std::atomic<int> inner{0};
  std::atomic<bool> nested_elsewhere{false};
  ex.parallel_for(4, [&](std::size_t) {
    const auto me = std::this_thread::get_id();
    ex.parallel_for(8, [&](std::size_t) {
      ++inner;
      if (std::this_thread::get_id() != me) nested_elsewhere = true;
    });
  });
  EXPECT_EQ(inner.load(), 32);
  EXPECT_FALSE(nested_elsewhere.load()) << "a nested call left its thread";
}

TEST(Executor, CallsFromSeveralThreadsTakeTurns) {
  Executor ex(3);
  std::atomic<long> total{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 3; ++c) {
    callers.emplace_back([&] {
      for (int k = 0; k < 50; ++k)
        ex.parallel_for(4, [&](std::size_t i) { total += static_cast<long>(i) + 1; });
    });
  }
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(total.load(), 3L * 50 * (1 + 2 + 3 + 4));
}

TEST(Executor, SizedFromTheCpusTheProcessMayUse) {
  EXPECT_GE(available_cpus(), 1);
  EXPECT_LE(available_cpus(), affinity_count());
  EXPECT_EQ(Executor().threads(), available_cpus());
  EXPECT_EQ(Executor(0).threads(), available_cpus());

  // As under `taskset -c C`: restricted to one CPU, the default executor has one
  // thread (std::thread::hardware_concurrency() would still count every CPU).
  cpu_set_t before;
  CPU_ZERO(&before);
  ASSERT_EQ(sched_getaffinity(0, sizeof before, &before), 0);
  int first = 0;
  while (!CPU_ISSET(first, &before)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);
  const int restricted = available_cpus();
  const int default_threads = Executor().threads();
  ASSERT_EQ(sched_setaffinity(0, sizeof before, &before), 0);
  EXPECT_EQ(restricted, 1);
  EXPECT_EQ(default_threads, 1);
}

// A cgroup v1 `cpu` group made for one test below the group this process is in, the
// process moved into it (cgroup.procs) and back out, and the group removed, on every
// way out. Needs root and a writable cgroup v1 `cpu` hierarchy at /sys/fs/cgroup/cpu
// (or cpu,cpuacct); `made()` is false otherwise.
class CpuGroup {
 public:
  // `inner`: the process goes into a child group of the one made, so that only an
  // ancestor of its own group carries the quota set with quota_cpus().
  explicit CpuGroup(bool inner) {
    std::string own;  // this process's path in the `cpu` hierarchy
    std::ifstream groups("/proc/self/cgroup");
    for (std::string line; std::getline(groups, line);) {
      const auto a = line.find(':'), b = line.find(':', a + 1);
      std::istringstream controllers(line.substr(a + 1, b - a - 1));
      for (std::string c; std::getline(controllers, c, ',');) {
        if (c == "cpu") own = line.substr(b + 1);
      }
    }
    for (const char* mount : {"/sys/fs/cgroup/cpu", "/sys/fs/cgroup/cpu,cpuacct"}) {
      std::filesystem::path home = mount;
      if (own != "/") home += own;
      if (own.empty() || !std::filesystem::exists(home / "cgroup.procs")) continue;
      std::error_code ec;
      outer_ = home / ("executor-test-" + std::to_string(::getpid()));
      if (!std::filesystem::create_directory(outer_, ec)) {
        outer_.clear();
        continue;
      }
      home_ = home;
      leaf_ = inner ? outer_ / "inner" : outer_;
      if (inner && !std::filesystem::create_directory(leaf_, ec)) return;
      if (write(leaf_ / "cgroup.procs", std::to_string(::getpid()))) moved_ = true;
      return;
    }
  }
  ~CpuGroup() {
    if (moved_) write(home_ / "cgroup.procs", std::to_string(::getpid()));
    std::error_code ec;
    if (leaf_ != outer_) std::filesystem::remove(leaf_, ec);
    if (!outer_.empty()) std::filesystem::remove(outer_, ec);
  }
  CpuGroup(const CpuGroup&) = delete;
  CpuGroup& operator=(const CpuGroup&) = delete;

  [[nodiscard]] bool made() const { return moved_; }
  // The quota, in CPUs, of the group made (the outer one).
  bool quota_cpus(double cpus) {
    std::ifstream p(outer_ / "cpu.cfs_period_us");
    double period = 0;
    return p >> period && period > 0 &&
           write(outer_ / "cpu.cfs_quota_us", std::to_string(std::lround(cpus * period)));
  }

 private:
  static bool write(const std::filesystem::path& file, const std::string& text) {
    std::ofstream f(file);
    f << text << std::flush;
    return static_cast<bool>(f);
  }
  std::filesystem::path home_, outer_, leaf_;
  bool moved_ = false;
};

// As under a container's or a batch scheduler's CPU quota: a quota of one CPU on the
// process's own group, or on a group above it, gives one thread; a quota of 1.5 CPUs
// counts as 2 (rounded up), never more than the affinity mask allows.
TEST(Executor, SizedDownToTheCgroupQuota) {
  const int mask = affinity_count();
  for (const bool inner : {false, true}) {
    CpuGroup g(inner);
    if (!g.made()) GTEST_SKIP() << "needs root and a writable cgroup v1 cpu hierarchy";
    EXPECT_EQ(available_cpus(), mask) << "a new group without a quota";
    ASSERT_TRUE(g.quota_cpus(1));
    EXPECT_EQ(available_cpus(), 1) << (inner ? "quota on the parent group" : "own group");
    EXPECT_EQ(Executor().threads(), 1);
    ASSERT_TRUE(g.quota_cpus(1.5));
    EXPECT_EQ(available_cpus(), std::min(mask, 2));
  }
}

// cgroup_cpu_quota on hierarchies made in a temporary directory: the two files in the
// kernel's formats (proc(5): /proc/PID/cgroup "ID:CONTROLLERS:PATH", /proc/PID/mountinfo
// "ID PARENT MAJ:MIN ROOT POINT OPTIONS ... - TYPE SOURCE SUPER_OPTIONS") and the
// quota files under the mount points, as a v2 (Debian 12's default), v1 or hybrid
// machine has them.
class CgroupTree {
 public:
  // A line of mountinfo for a hierarchy of `type` (cgroup2, or cgroup with `options`)
  // whose `root` is mounted at dir/`point`.
  void mount(const std::string& point, const std::string& type, const std::string& options = "",
             const std::string& root = "/") {
    std::string at = (dir_.path() / point).string();
    std::string escaped;  // the kernel writes a space as \040
    for (const char c : at) escaped += c == ' ' ? std::string("\\040") : std::string(1, c);
    const std::string id = std::to_string(30 + mounts_++);
    mountinfo_ += id + " 25 0:" + id + " " + root + " " + escaped +
                  " rw,nosuid,nodev,noexec,relatime shared:9 - " + type + " " + type + " rw" +
                  (options.empty() ? "" : "," + options) + "\n";
  }
  void file(const std::string& path, const std::string& text) {
    const std::filesystem::path f = dir_.path() / path;
    std::filesystem::create_directories(f.parent_path());
    std::ofstream(f) << text;
  }
  // A v1 group's cpu.cfs_quota_us and cpu.cfs_period_us, in µs.
  void v1_quota(const std::string& group, const std::string& quota, const std::string& period) {
    file(group + "/cpu.cfs_quota_us", quota + "\n");
    file(group + "/cpu.cfs_period_us", period + "\n");
  }
  std::optional<int> quota(const std::string& proc_cgroup) {
    fixtures::write_text(dir_.path().string(), "cgroup", proc_cgroup);
    fixtures::write_text(dir_.path().string(), "mountinfo",
                         "21 27 0:20 / /proc rw,relatime - proc proc rw\n" + mountinfo_);
    return cgroup_cpu_quota(dir_.file("cgroup"), dir_.file("mountinfo"));
  }

 private:
  fixtures::TempDir dir_{"cgroup"};
  std::string mountinfo_;
  int mounts_ = 0;
};

TEST(CgroupQuota, V2OwnGroupRoundedUp) {
  CgroupTree t;
  t.mount("fs", "cgroup2");
  t.file("fs/user.slice/job/cpu.max", "150000 100000\n");
  EXPECT_EQ(t.quota("0::/user.slice/job\n"), 2);  // 1.5 CPUs
}

TEST(CgroupQuota, V2TightestOfTheGroupAndThoseAboveIt) {
  CgroupTree t;
  t.mount("fs", "cgroup2");
  t.file("fs/user.slice/cpu.max", "100000 100000\n");
  t.file("fs/user.slice/job/cpu.max", "300000 100000\n");
  t.file("fs/cpu.max", "max 100000\n");
  EXPECT_EQ(t.quota("0::/user.slice/job\n"), 1);
}

TEST(CgroupQuota, V2WithoutAQuotaIsNone) {
  CgroupTree t;
  t.mount("fs", "cgroup2");
  t.file("fs/user.slice/job/cpu.max", "max 100000\n");
  EXPECT_EQ(t.quota("0::/user.slice/job\n"), std::nullopt);
  EXPECT_EQ(t.quota("0::/elsewhere\n"), std::nullopt);  // no cpu.max file at all
}

// A container sees its own group mounted as the hierarchy's root (mountinfo ROOT is
// the group's path): the quota files are under the mount point directly.
TEST(CgroupQuota, V2ContainerMountedAtItsOwnGroup) {
  CgroupTree t;
  t.mount("fs", "cgroup2", "", "/kubepods/pod1");
  t.file("fs/cpu.max", "200000 100000\n");
  t.file("fs/ctr/cpu.max", "50000 100000\n");
  EXPECT_EQ(t.quota("0::/kubepods/pod1\n"), 2);
  EXPECT_EQ(t.quota("0::/kubepods/pod1/ctr\n"), 1);
}

TEST(CgroupQuota, MountPointWithASpace) {
  CgroupTree t;
  t.mount("a dir", "cgroup2");
  t.file("a dir/j/cpu.max", "400000 100000\n");
  EXPECT_EQ(t.quota("0::/j\n"), 4);
}

TEST(CgroupQuota, V1CpuControllerAmongOthers) {
  CgroupTree t;
  t.mount("cpu,cpuacct", "cgroup", "cpu,cpuacct");
  t.mount("memory", "cgroup", "memory");
  t.v1_quota("cpu,cpuacct/batch/j1", "50000", "100000");
  t.v1_quota("cpu,cpuacct/batch", "-1", "100000");
  EXPECT_EQ(t.quota("5:memory:/batch/j1\n4:cpu,cpuacct:/batch/j1\n0::/batch/j1\n"), 1);
}

// A hybrid machine has both; each hierarchy's quota applies, the tighter wins.
TEST(CgroupQuota, HybridTakesTheTighterOfBoth) {
  CgroupTree t;
  t.mount("unified", "cgroup2");
  t.mount("cpu", "cgroup", "cpu");
  t.file("unified/g/cpu.max", "300000 100000\n");
  t.v1_quota("cpu/g", "200000", "100000");
  EXPECT_EQ(t.quota("3:cpu:/g\n0::/g\n"), 2);
}

TEST(CgroupQuota, UnreadableFilesAreNoQuota) {
  EXPECT_EQ(cgroup_cpu_quota("/nonexistent/cgroup", "/nonexistent/mountinfo"), std::nullopt);
}

}  // namespace
}  // namespace mountscreen::exec
