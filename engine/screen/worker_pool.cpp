#include "engine/screen/worker_pool.hpp"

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

class Pool {
 public:
  static Pool& instance() {
    static Pool pool;
    return pool;
  }

  void start(std::size_t threads) {
    const std::lock_guard turn(turn_);
    grow(threads);
  }

  void run(std::size_t n, const std::function<void(std::size_t)>& task) {
    const std::lock_guard turn(turn_);
    grow(n - 1);
    {
      const std::lock_guard lock(mutex_);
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
    while (next_ < n_) take(lock);
    done_.wait(lock, [&] { return running_ == 0; });
    task_ = nullptr;
    for (const std::exception_ptr& e : errors_) {
      if (e) {
        const std::exception_ptr first = e;
        lock.unlock();
        std::rethrow_exception(first);
      }
    }
  }

  ~Pool() {
    {
      const std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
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

  // With `lock` held and next_ < n_: runs the next index, unlocked meanwhile.
  void take(std::unique_lock<std::mutex>& lock) {
    const std::size_t i = next_++;
    ++running_;
    const auto* task = task_;
    lock.unlock();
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
      wake_.wait(lock, [&] { return stop_ || (task_ != nullptr && next_ < n_); });
      if (stop_) return;
      take(lock);
    }
  }

  std::mutex turn_;  // one run (or start) at a time
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> threads_;
  const std::function<void(std::size_t)>* task_ = nullptr;
  std::size_t n_ = 0, next_ = 0, running_ = 0;
  std::vector<std::exception_ptr> errors_;
  bool stop_ = false;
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
