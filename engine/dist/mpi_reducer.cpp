// The MPI Reducer and dist::start of the `screen-mpi` program (launch.hpp). Built only
// where find_package(MPI) succeeds; nothing else of the engine includes <mpi.h>.
//
// MPI calls come from one thread at a time (reducer.hpp), not always the main one
// (announce_failure and peer_failed run in progress callbacks on the executor's
// threads): MPI_THREAD_SERIALIZED. The communicator is a duplicate of MPI_COMM_WORLD,
// so that the failure notices' tag cannot meet another library's messages.
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>

#include "engine/diag/diagnostic.hpp"
#include "engine/dist/launch.hpp"

namespace mountscreen::dist {

namespace {

constexpr int kFailureTag = 7101;

int to_count(std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::length_error("an MPI message of more than 2 GiB");
  }
  return static_cast<int>(n);
}

class MpiReducer final : public Reducer {
 public:
  MpiReducer() {
    MPI_Comm_dup(MPI_COMM_WORLD, &comm_);
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  ~MpiReducer() override {
    if (!notices_.empty())
      MPI_Waitall(to_count(notices_.size()), notices_.data(), MPI_STATUSES_IGNORE);
    MPI_Comm_free(&comm_);
    MPI_Finalize();
  }
  MpiReducer(const MpiReducer&) = delete;
  MpiReducer& operator=(const MpiReducer&) = delete;

  [[nodiscard]] int rank() const noexcept override { return rank_; }
  [[nodiscard]] int size() const noexcept override { return size_; }

  void sum(std::span<std::uint64_t> v) override {
    all_reduce(v.data(), v.size(), MPI_UINT64_T, MPI_SUM, 8);
  }
  void min(std::span<double> v) override { all_reduce(v.data(), v.size(), MPI_DOUBLE, MPI_MIN, 8); }
  void max(std::span<double> v) override { all_reduce(v.data(), v.size(), MPI_DOUBLE, MPI_MAX, 8); }

  [[nodiscard]] std::vector<std::string> gather(std::string_view mine) override {
    const int n = to_count(mine.size());
    std::vector<int> counts(rank_ == 0 ? static_cast<std::size_t>(size_) : 0);
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
    std::vector<int> displs;
    std::string all;
    if (rank_ == 0) all = buffer_for(counts, displs);
    MPI_Gatherv(mine.data(), n, MPI_CHAR, all.data(), counts.data(), displs.data(), MPI_CHAR, 0,
                comm_);
    count(sizeof n + mine.size(), rank_ == 0 ? all.size() + counts.size() * sizeof n : 0, 2);
    return rank_ == 0 ? split(all, counts, displs) : std::vector<std::string>{};
  }

  [[nodiscard]] std::vector<std::string> all_gather(std::string_view mine) override {
    const int n = to_count(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(size_));
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
    std::vector<int> displs;
    std::string all = buffer_for(counts, displs);
    MPI_Allgatherv(mine.data(), n, MPI_CHAR, all.data(), counts.data(), displs.data(), MPI_CHAR,
                   comm_);
    count(sizeof n + mine.size(), all.size() + counts.size() * sizeof n, 2);
    return split(all, counts, displs);
  }

  void broadcast(std::string& bytes, int root) override {
    std::uint64_t n = bytes.size();
    MPI_Bcast(&n, 1, MPI_UINT64_T, root, comm_);
    bytes.resize(n);
    MPI_Bcast(bytes.data(), to_count(n), MPI_CHAR, root, comm_);
    const std::uint64_t moved = sizeof n + n;
    count(rank_ == root ? moved : 0, rank_ == root ? 0 : moved, 2);
  }

  void announce_failure() override {
    if (announced_) return;
    announced_ = true;
    for (int r = 0; r < size_; ++r) {
      if (r == rank_) continue;
      notices_.emplace_back();
      MPI_Isend(&notice_, 1, MPI_INT, r, kFailureTag, comm_, &notices_.back());
    }
  }

  [[nodiscard]] bool peer_failed() override {
    if (!peer_failed_) {
      int flag = 0;
      MPI_Iprobe(MPI_ANY_SOURCE, kFailureTag, comm_, &flag, MPI_STATUS_IGNORE);
      peer_failed_ = flag != 0;
    }
    return peer_failed_;
  }

  [[nodiscard]] Traffic traffic() const noexcept override { return traffic_; }

  void abort(int exit_code) noexcept override {
    std::fflush(stdout);
    std::fflush(stderr);
    MPI_Abort(comm_, exit_code);
  }

 protected:
  void collect_notices(const std::vector<int>& announcers) override {
    for (const int r : announcers) {
      if (r == rank_) continue;
      int notice = 0;
      MPI_Recv(&notice, 1, MPI_INT, r, kFailureTag, comm_, MPI_STATUS_IGNORE);
    }
    if (!notices_.empty())
      MPI_Waitall(to_count(notices_.size()), notices_.data(), MPI_STATUSES_IGNORE);
    notices_.clear();
    announced_ = false;
    peer_failed_ = false;
  }
  [[nodiscard]] bool announced() const noexcept override { return announced_; }

 private:
  void all_reduce(void* data, std::size_t n, MPI_Datatype type, MPI_Op op, std::size_t width) {
    MPI_Allreduce(MPI_IN_PLACE, data, to_count(n), type, op, comm_);
    count(n * width, n * width, 1);
  }
  void count(std::uint64_t sent, std::uint64_t received, std::uint64_t calls) {
    traffic_.bytes_sent += sent;
    traffic_.bytes_received += received;
    traffic_.collectives += calls;
  }
  static std::string buffer_for(const std::vector<int>& counts, std::vector<int>& displs) {
    displs.resize(counts.size());
    std::size_t total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
      displs[r] = to_count(total);
      total += static_cast<std::size_t>(counts[r]);
    }
    to_count(total);
    return std::string(total, '\0');
  }
  static std::vector<std::string> split(const std::string& all, const std::vector<int>& counts,
                                        const std::vector<int>& displs) {
    std::vector<std::string> out;
    out.reserve(counts.size());
    for (std::size_t r = 0; r < counts.size(); ++r) {
      out.emplace_back(all, static_cast<std::size_t>(displs[r]),
                       static_cast<std::size_t>(counts[r]));
    }
    return out;
  }

  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  int notice_ = 1;  // the failure notice's payload (its buffer must outlive the sends)
  std::vector<MPI_Request> notices_;
  bool announced_ = false, peer_failed_ = false;
  Traffic traffic_;
};

}  // namespace

std::unique_ptr<Reducer> start(int& argc, char**& argv) {
  if (!launcher_size()) return std::make_unique<LocalReducer>();
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    Diagnostic d;
    d.code = "mpi-threads";
    d.message = "the MPI library offers no MPI_THREAD_SERIALIZED support";
    d.hint = "use an MPI library built with thread support (Debian's Open MPI is)";
    throw RunError(std::move(d));
  }
  return std::make_unique<MpiReducer>();
}

}  // namespace mountscreen::dist
