// The ranks of a run and what they exchange. A run is one process (LocalReducer) or
// one rank of P started by a launcher (mpirun, srun: MpiReducer, engine/dist/mpi_reducer.cpp,
// built only where MPI is found). Generation and screening are written once against
// this interface: with one rank every collective is the identity, so a build without
// MPI runs the very same code path.
//
// Collectives (sum, min, max, gather, all_gather, broadcast, settle): every rank calls
// them in the same order with the same element counts, from one thread at a time
// (MPI_THREAD_SERIALIZED). announce_failure and peer_failed are not collective: they
// may be called from any one thread of the rank at a time, e.g. a progress callback.
//
// Errors: a rank that fails keeps to the collective order by calling settle() with
// its exception, which every rank calls at the same point; settle() then throws the
// error of the lowest failing rank on every rank, so that every rank stops, each
// with the same exit code, and rank 0 alone prints it (main). A rank that stopped
// because another failed (peer_failed) passes PeerFailed, which is never the
// error reported.
//
// Ownership: the launcher (dist::start, launch.hpp) makes the one Reducer of a
// process; everything else borrows it (a `Reducer&`, or a pointer that may be null
// for "one process").
#pragma once

#include <cstdint>
#include <exception>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mountscreen::dist {

// What this rank's collectives moved, in payload bytes (the MPI buffers given to each
// call; what the network carries is a small multiple of it, depending on the MPI
// library's algorithm: docs/scaling.md).
struct Traffic {
  std::uint64_t collectives = 0;     // collective calls made
  std::uint64_t bytes_sent = 0;      // payload this rank contributed
  std::uint64_t bytes_received = 0;  // payload this rank was given back
};

// Thrown by a rank that stopped its work because peer_failed() became true: settle()
// then reports the error of the rank that failed.
struct PeerFailed : std::runtime_error {
  PeerFailed() : std::runtime_error("stopped: another rank failed") {}
};

class Reducer {
 public:
  virtual ~Reducer() = default;

  [[nodiscard]] virtual int rank() const noexcept = 0;  // 0-based
  [[nodiscard]] virtual int size() const noexcept = 0;  // number of ranks, >= 1

  // Element-wise over all ranks, in place: every rank gets the result. Integer sums
  // are exact and so independent of the order ranks are combined in.
  virtual void sum(std::span<std::uint64_t> values) = 0;
  virtual void min(std::span<double> values) = 0;
  virtual void max(std::span<double> values) = 0;
  // Every rank's bytes, in rank order, on rank 0 (empty elsewhere); each at most 2 GiB.
  [[nodiscard]] virtual std::vector<std::string> gather(std::string_view mine) = 0;
  // The same on every rank.
  [[nodiscard]] virtual std::vector<std::string> all_gather(std::string_view mine) = 0;
  // Rank `root`'s `bytes` on every rank.
  virtual void broadcast(std::string& bytes, int root) = 0;

  // Tells the other ranks, without waiting for them, that this one has failed. At
  // most once per process; before the settle() that reports the failure.
  virtual void announce_failure() = 0;
  // Whether another rank has announced a failure.
  [[nodiscard]] virtual bool peer_failed() = 0;

  [[nodiscard]] virtual Traffic traffic() const noexcept = 0;

  // Collective. `local` is this rank's error (null: none). When no rank has one,
  // returns. Otherwise every rank throws the error of the lowest rank whose error is
  // not PeerFailed (that rank rethrows its own exception; the others an InputError,
  // RunError or std::runtime_error with the same diagnostics and text), and
  // error_settled() is true from then on.
  void settle(std::exception_ptr local);
  // Runs `work` and settles its outcome: settle(exception of work, or null).
  template <class F>
  void settled(F&& work) {
    std::exception_ptr e;
    try {
      work();
    } catch (...) {
      e = std::current_exception();
    }
    settle(e);
  }
  // Whether the error being handled came out of settle(): every rank has it, rank 0
  // prints it. An error that did not is one rank's alone, and the run must be
  // aborted (abort()) lest the others wait for it forever.
  [[nodiscard]] bool error_settled() const noexcept { return settled_; }
  // Ends every rank of the run with `exit_code`, now (MPI_Abort); with one rank, does nothing.
  virtual void abort(int exit_code) noexcept = 0;

 protected:
  // Within settle(): receives the failure notices of the ranks listed (those that
  // called announce_failure) and completes this rank's own announcement, so that no
  // message of announce_failure is left in flight.
  virtual void collect_notices(const std::vector<int>& announcers) = 0;
  [[nodiscard]] virtual bool announced() const noexcept = 0;

 private:
  bool settled_ = false;
};

// One process: every collective returns what it was given.
class LocalReducer final : public Reducer {
 public:
  [[nodiscard]] int rank() const noexcept override { return 0; }
  [[nodiscard]] int size() const noexcept override { return 1; }
  void sum(std::span<std::uint64_t>) override {}
  void min(std::span<double>) override {}
  void max(std::span<double>) override {}
  [[nodiscard]] std::vector<std::string> gather(std::string_view mine) override {
    return {std::string(mine)};
  }
  [[nodiscard]] std::vector<std::string> all_gather(std::string_view mine) override {
    return {std::string(mine)};
  }
  void broadcast(std::string&, int) override {}
  void announce_failure() override {}
  [[nodiscard]] bool peer_failed() override { return false; }
  [[nodiscard]] Traffic traffic() const noexcept override { return {}; }
  void abort(int) noexcept override {}

 protected:
  void collect_notices(const std::vector<int>&) override {}
  [[nodiscard]] bool announced() const noexcept override { return false; }
};

// The error `e` as bytes another rank turns back into an exception with
// rethrow_serialized (kind, diagnostics, source text; another exception's what()).
std::string serialize_error(std::exception_ptr e);
[[noreturn]] void rethrow_serialized(const std::string& bytes);

// The part of n items [begin, end) that part k of `parts` holds: contiguous, in
// order, sizes differing by at most one (the first n % parts parts hold one more).
struct Range {
  std::uint64_t begin = 0, end = 0;
};
Range part_range(std::uint64_t n, std::uint64_t parts, std::uint64_t k);

}  // namespace mountscreen::dist
