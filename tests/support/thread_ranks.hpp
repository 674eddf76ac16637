// P ranks of a run as P threads of one test process: each thread gets its own
// dist::Reducer whose collectives meet the other threads' (every collective is an
// all-gather of bytes through shared memory, the rest computed from it on each rank).
// For unit tests of code written against dist::Reducer, without mpirun.
//
// Failure notices are not modelled: peer_failed() is always false, so a test body
// must fail only through settle() (as the code under test does), or every rank alike.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/dist/reducer.hpp"

namespace mountscreen::fixtures {

class ThreadRanks {
 public:
  explicit ThreadRanks(int size) : size_(size), slots_(static_cast<std::size_t>(size)) {}

  // Runs body(reducer) on one thread per rank and waits for all; rethrows the error of
  // the lowest rank that threw.
  void run(const std::function<void(dist::Reducer&)>& body) {
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(size_));
    std::vector<std::thread> threads;
    for (int r = 0; r < size_; ++r) {
      threads.emplace_back([&, r] {
        Rank rank(*this, r);
        try {
          body(rank);
        } catch (...) {
          errors[static_cast<std::size_t>(r)] = std::current_exception();
        }
      });
    }
    for (std::thread& t : threads) t.join();
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
  }

 private:
  // Every rank's bytes, in rank order, on every rank.
  std::vector<std::string> exchange(int rank, std::string mine) {
    std::unique_lock lock(mutex_);
    const std::uint64_t round = round_;
    slots_[static_cast<std::size_t>(rank)] = std::move(mine);
    if (++arrived_ == size_) {
      // The last to arrive publishes; nobody can overwrite `result_` before every rank
      // has copied it, since the next round needs every rank to arrive again.
      result_ = slots_;
      arrived_ = 0;
      ++round_;
      done_.notify_all();
    } else {
      done_.wait(lock, [&] { return round_ != round; });
    }
    return result_;
  }

  class Rank final : public dist::Reducer {
   public:
    Rank(ThreadRanks& hub, int rank) : hub_(hub), rank_(rank) {}
    [[nodiscard]] int rank() const noexcept override { return rank_; }
    [[nodiscard]] int size() const noexcept override { return hub_.size_; }
    void sum(std::span<std::uint64_t> v) override {
      combine(v, [](std::uint64_t a, std::uint64_t b) { return a + b; });
    }
    void min(std::span<double> v) override {
      combine(v, [](double a, double b) { return std::min(a, b); });
    }
    void max(std::span<double> v) override {
      combine(v, [](double a, double b) { return std::max(a, b); });
    }
    [[nodiscard]] std::vector<std::string> gather(std::string_view mine) override {
      auto all = all_gather(mine);
      if (rank_ != 0) all.clear();
      return all;
    }
    [[nodiscard]] std::vector<std::string> all_gather(std::string_view mine) override {
      ++traffic_.collectives;
      traffic_.bytes_sent += mine.size();
      auto all = hub_.exchange(rank_, std::string(mine));
      for (const std::string& s : all) traffic_.bytes_received += s.size();
      return all;
    }
    void broadcast(std::string& bytes, int root) override {
      bytes = all_gather(rank_ == root ? bytes : std::string())[static_cast<std::size_t>(root)];
    }
    void announce_failure() override { announced_ = true; }
    [[nodiscard]] bool peer_failed() override { return false; }
    [[nodiscard]] dist::Traffic traffic() const noexcept override { return traffic_; }
    void abort(int) noexcept override { std::abort(); }

   protected:
    void collect_notices(const std::vector<int>&) override { announced_ = false; }
    [[nodiscard]] bool announced() const noexcept override { return announced_; }

   private:
    template <class T, class Op>
    void combine(std::span<T> v, Op op) {
      const auto all = all_gather(
          std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)));
      for (std::size_t i = 0; i < v.size(); ++i) {
        T acc;
        std::memcpy(&acc, all[0].data() + i * sizeof(T), sizeof(T));
        for (std::size_t r = 1; r < all.size(); ++r) {
          T x;
          std::memcpy(&x, all[r].data() + i * sizeof(T), sizeof(T));
          acc = op(acc, x);
        }
        v[i] = acc;
      }
    }

    ThreadRanks& hub_;
    int rank_;
    bool announced_ = false;
    dist::Traffic traffic_;
  };

  const int size_;
  std::mutex mutex_;
  std::condition_variable done_;
  std::vector<std::string> slots_, result_;
  int arrived_ = 0;
  std::uint64_t round_ = 0;
};

}  // namespace mountscreen::fixtures
