// The scan behind evaluate(): every rule set over every row of a dataset in one pass,
// as four stages.
//
//   plan           which columns every rule set reads (projection), what each batch's
//                  row-group statistics decide (Dataset::column_ranges, expr::truth_of)
//                  and so which column chunks stay unread: known before any data is
//   read_chunk     decodes the next column chunk in file order into its batch's buffer
//   evaluate_piece runs each rule set's program over a piece of a decoded batch's rows
//                  and bins the valid rows' metric (and, without kept rows, gathers the
//                  rows of the chosen bins)
//   reduce         adds the per-thread counts, bins and gathered rows into the results
//
// Threads: run() asks options.executor (not owned; null: the caller's thread) for its
// threads once, and each of them takes the first piece of rows ready to evaluate, else
// the next chunk to read; no barrier between batches. A task waits only for work that
// the tasks already running can finish (the executor's parallel_for contract).
// Memory: at most max(2, threads) batches of the projected columns are held at once
// (a buffer is taken when a batch's first chunk is handed out and given back when its
// last piece is evaluated), plus the per-row outputs when rows are kept, else the rows
// gathered in the chosen bins (a share of the rows that shrinks as 1 / sqrt(rows) at
// each choice).
// Determinism: every piece writes its own slice of the per-row outputs, counts are
// integer sums and bins integer counts, so the results do not depend on the thread
// count or the timing of the batches; the gathered rows' order inside a bin may.
// Bin scale: from the file's statistics, else from the first batch's metric; batches
// decoded before the first wait until it is. Without kept rows, options.gather sees the
// bins of batch 0 before any later batch is evaluated, then those of batches [0, k)
// before batch k is, for k = 2, 4, 8, ... below the batch count (the later choices
// narrow the first: see narrow_gather), so its choices do not depend on the timing.
// Errors: of several damaged chunks the first in file order is thrown (the chunks before
// it were all handed out before it, and each read runs to its end); else the first
// error of an evaluation or of the gather chooser. Either stops the hand-out, as does
// the executor's stop request (exec::Cancelled, seen between two chunks or pieces).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <vector>

#include "engine/expr/program.hpp"
#include "engine/screen/evaluation.hpp"

namespace mountscreen::screen {

class ScanPipeline {
 public:
  // std::logic_error for options that cannot work (see EvaluateOptions::keep_rows).
  // The rule sets and `data` are not owned and must outlive the pipeline.
  ScanPipeline(const std::vector<const expr::RuleSet*>& rule_sets, const io::Dataset& data,
               EvaluateOptions options);
  ScanPipeline(const ScanPipeline&) = delete;
  ScanPipeline& operator=(const ScanPipeline&) = delete;
  ~ScanPipeline();

  // Reads and evaluates the dataset (once per pipeline); per rule set, in the order given.
  std::vector<RuleSetRows> run();

 private:
  // Stage 1: what is read. A slot is one of a rule set's columns (expr::BoundExpr::slot).
  struct Plan {
    std::vector<std::string> names;                        // the columns read, each once
    int id_column = -1;                                    // index in `names` (per-row detail only)
    std::vector<std::vector<std::size_t>> column_of_slot;  // per rule set, per slot
    std::vector<std::size_t> metric_column;                // per rule set
    std::vector<std::size_t> batch_offset;                 // per batch, + 1: its first row
    // Per batch, per rule set: what the statistics decide per requirement (empty: nothing).
    std::vector<std::vector<std::vector<expr::Truth>>> decided;
    std::vector<std::vector<std::uint8_t>> skip;  // per batch, per column: left unread
    struct Chunk {
      std::size_t batch, column;
    };
    std::vector<Chunk> chunks;  // the chunks read, in file order
    ScanStats stats;
  };
  // One batch's decoded columns, and how far its reading and evaluation are.
  struct Buffer {
    io::BatchView view;
    std::size_t batch = 0;
    std::size_t chunks_left = 0;  // chunks not yet decoded
    std::size_t pieces_left = 0;  // pieces not yet evaluated
  };
  struct Piece {
    std::size_t buffer, begin, end;  // rows [begin, end) of the buffer's batch
  };
  // Per requirement of one rule set: valid rows it fails, and those it alone excludes.
  struct FailureCounts {
    std::vector<std::int64_t> fails, alone;
  };
  // Per-thread state: a program per rule set and what it has counted so far.
  struct Worker {
    std::vector<expr::Program> programs;
    expr::BatchInput input;
    expr::BatchOutput result;
    std::vector<FailureCounts> failures;  // per rule set
    std::vector<std::uint16_t> n_failed;  // per row of a program batch
    std::vector<MetricBinCounter> bins;   // per rule set, when asked
    std::size_t rows_binned = 0;          // since the bins were last flushed
    RowVector<std::uint8_t> flags;        // without kept rows: one program batch's flags
    std::vector<GatheredRows> gathered;   // per rule set, without kept rows
  };
  // Where one program batch's per-row outputs go.
  struct RowSink {
    double* metric;       // null: not kept
    std::uint8_t* flags;  // kept, or scratch
  };
  // The shared work state, guarded by `mutex`.
  struct Schedule {
    std::mutex mutex;
    std::condition_variable wake;  // something to do, or the scan is over
    std::vector<Buffer> buffers;
    std::vector<std::size_t> free_buffers;
    std::vector<std::ptrdiff_t> buffer_of;  // per batch: its buffer once handed out, else -1
    std::size_t next_chunk = 0;             // in Plan::chunks
    std::vector<Piece> ready;               // pieces to evaluate, taken from the front
    std::size_t next_ready = 0;
    std::vector<std::size_t> waiting;  // decoded buffers waiting for the bin scale or the choice
    bool scale_known = false;
    bool gather_pending = false;  // the chooser has not seen the first batch yet
    // The batches before it may be evaluated; once they are, the gather choice is made
    // (again) from their bins, and it doubles. All of them with kept rows.
    std::size_t choice_at = 0;
    bool choose_now = false;       // the batches before choice_at are evaluated: choose
    std::size_t first_buffer = 0;  // the first batch's, kept until the choice is made
    std::size_t batches_done = 0;
    bool stop = false;                             // an error: hand out nothing more
    std::vector<std::exception_ptr> chunk_errors;  // per chunk
    std::exception_ptr other_error;
  };

  void plan();
  void plan_columns();
  void plan_statistics();
  void allocate_outputs();
  void make_workers();
  void set_scale_from_file();

  void work(std::size_t thread);
  // With the lock held, each releasing it while it decodes or evaluates.
  bool read_chunk(std::size_t thread, std::unique_lock<std::mutex>& lock);
  void evaluate_next_piece(Worker& w, std::unique_lock<std::mutex>& lock);
  void choose_if_due(Worker& w, std::unique_lock<std::mutex>& lock);
  void stop_with(std::exception_ptr error);
  // With the lock held: the batches' progress.
  void batch_decoded(std::size_t buffer);
  void release_waiting();
  void publish(std::size_t buffer);
  void batch_evaluated(std::size_t buffer);

  // Without the lock.
  void evaluate_piece(Worker& w, const Piece& piece);
  void run_program(Worker& w, std::size_t r, std::size_t batch, const io::BatchView& view,
                   std::size_t start, std::size_t rows);
  RowSink sink_for(Worker& w, std::size_t r, std::size_t batch, std::size_t start);
  void record_detail(const expr::BatchOutput& res, std::size_t r, std::size_t batch,
                     const io::BatchView& view, std::size_t start, std::size_t rows);
  void bin_rows(Worker& w, std::size_t r, std::size_t batch, const double* metric,
                const RowSink& sink, std::size_t rows);
  // The gather choice, while no piece is evaluated.
  [[nodiscard]] std::vector<MetricBins> bins_so_far() const;
  std::vector<std::vector<KeyRange>> ranges_from(const std::vector<MetricBins>& bins);
  void choose_gather(Worker& w);
  void narrow_gather();

  std::vector<RuleSetRows> reduce();

  const std::vector<const expr::RuleSet*> rule_sets_;
  const io::Dataset& data_;
  const EvaluateOptions options_;
  std::size_t threads_ = 1;
  std::size_t n_rows_ = 0;
  Plan plan_;
  std::vector<std::size_t> column_refs_;  // io::Dataset::resolve of plan_.names
  std::vector<RuleSetRows> out_;
  std::vector<Worker> workers_;
  std::mutex bins_mutex_;  // for the workers' overflow flushes into out_
  Schedule s_;
  // Without kept rows: the first batch's flags until the choice, then the chosen bins.
  std::vector<RowVector<std::uint8_t>> first_flags_;
  std::vector<std::vector<std::uint8_t>> chosen_;  // per rule set, per bin
  std::vector<std::vector<CellSpan>> spans_;       // the same, as runs of cells
  bool ran_ = false;
};

}  // namespace mountscreen::screen
