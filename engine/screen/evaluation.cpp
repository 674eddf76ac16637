#include "engine/screen/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <mutex>

#include "engine/expr/program.hpp"
#include "engine/expr/ranges.hpp"

namespace mountscreen::screen {

namespace {

// Rows one worker evaluates at a time: large enough to amortise the hand-out, small
// enough that one big row group still keeps every core busy.
constexpr std::size_t kPieceRows = 16384;

void collect_slots(const expr::BoundExpr& e, std::vector<std::uint8_t>& used) {
  if (e.op == expr::Op::column) used[static_cast<std::size_t>(e.slot)] = 1;
  for (const auto& a : e.args) collect_slots(a, used);
}

// Per-thread evaluation state: a program per rule set and its counts.
struct Worker {
  std::vector<expr::Program> programs;
  expr::BatchOutput result;
  std::vector<std::vector<std::int64_t>> fails, alone;  // per rule set, per requirement
  std::vector<std::uint16_t> n_failed;                  // per row of a batch
  std::vector<MetricBinCounter> bins;                   // per rule set, when asked
  std::size_t rows_binned = 0;                          // since the bins were last flushed
  // Without kept rows: one program batch's flags, and the gathered rows.
  RowVector<std::uint8_t> flags;
  std::vector<GatheredRows> gathered;  // per rule set
};

// A worker's 32-bit bin counts are added into the totals before they could overflow.
constexpr std::size_t kFlushRows = std::size_t{1} << 31;

// The metric's bin scale from the values of one batch, when the file's statistics give
// none (values beyond that range share the edge bins: still exact).
BinScale metric_scale(const BatchView& view, std::size_t column) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  if (const double* v = view.values[column]) {
    for (std::size_t i = 0; i < view.rows; ++i) {
      lo = std::min(lo, v[i]);  // NaN never wins either comparison
      hi = std::max(hi, v[i]);
    }
  }
  return lo <= hi ? BinScale::covering(lo, hi) : BinScale{};
}

// Turns one program batch into per-row metric values `m` and flags, the counts, and
// (detail) the per-row outputs at `rows[offset..)`.
void record(const expr::BatchOutput& res, std::size_t n, const double* metric, double* m,
            std::uint8_t* flags, std::size_t offset, const BatchView& view, std::size_t view_start,
            int id_column, std::int64_t row_base, bool detail, RuleSetRows& rows,
            std::vector<std::int64_t>& fails, std::vector<std::int64_t>& alone,
            std::vector<std::uint16_t>& n_failed) {
  const std::uint8_t* valid = res.valid.data();
  const std::uint8_t* included = res.included.data();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (m != nullptr) {
    for (std::size_t i = 0; i < n; ++i) m[i] = valid[i] != 0 ? metric[i] : kNaN;
  }
  for (std::size_t i = 0; i < n; ++i) {
    flags[i] = static_cast<std::uint8_t>((valid[i] != 0 ? kValid : 0) |
                                         (included[i] != 0 ? kIncluded : 0));
  }
  // A requirement fails a valid row that it does not pass; it alone excludes the row
  // when no other requirement fails it.
  const std::size_t nq = res.passes.size();
  if (nq == 1) {  // a lone requirement alone excludes every row it fails
    const std::uint8_t* p = res.passes[0].data();
    std::uint32_t f = 0;
    for (std::size_t i = 0; i < n; ++i) f += static_cast<std::uint8_t>(valid[i] & (p[i] ^ 1U));
    fails[0] += f;
    alone[0] += f;
  }
  if (nq > 1) {
    n_failed.assign(n, 0);
    std::uint16_t* nf = n_failed.data();
    for (std::size_t q = 0; q < nq; ++q) {
      const std::uint8_t* p = res.passes[q].data();
      std::uint32_t f = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const auto fail = static_cast<std::uint8_t>(valid[i] & (p[i] ^ 1U));
        f += fail;
        nf[i] = static_cast<std::uint16_t>(nf[i] + fail);
      }
      fails[q] += f;
    }
    for (std::size_t q = 0; q < nq; ++q) {
      const std::uint8_t* p = res.passes[q].data();
      std::uint32_t a = 0;
      for (std::size_t i = 0; i < n; ++i)
        a += static_cast<std::uint32_t>((nf[i] == 1) & valid[i] & (p[i] ^ 1U));
      alone[q] += a;
    }
  }
  if (!detail) return;
  for (std::size_t i = 0; i < n; ++i) {
    int first = -1;
    if (valid[i] != 0) {
      for (std::size_t q = 0; q < nq; ++q) {
        if (res.passes[q][i] == 0) {
          first = static_cast<int>(q);
          break;
        }
      }
    }
    rows.first_failing[offset + i] = first;
    rows.ids[offset + i] =
        id_column >= 0 ? static_cast<std::int64_t>(
                             view.values[static_cast<std::size_t>(id_column)][view_start + i])
                       : row_base + static_cast<std::int64_t>(view_start + i);
  }
}

}  // namespace

std::vector<RuleSetRows> evaluate(const std::vector<const expr::RuleSet*>& rule_sets,
                                  const Dataset& data, const EvaluateOptions& options) {
  if (!options.keep_rows && (!options.metric_bins || !options.gather || options.per_row_detail)) {
    throw std::logic_error(
        "evaluate: without kept rows, metric bins and a gather chooser are needed, and no "
        "per-row detail");
  }
  // The union of the columns every rule set reads.
  std::vector<std::string> names;
  std::map<std::string, std::size_t> index;
  auto want = [&](const std::string& n) {
    if (index.emplace(n, names.size()).second) names.push_back(n);
  };
  for (const auto* rs : rule_sets) {
    for (const auto& c : rs->columns) want(c);
  }
  const bool with_ids = options.per_row_detail && data.has_column("id");
  if (with_ids) want("id");
  const int id_column = with_ids ? static_cast<int>(index.at("id")) : -1;

  // Per rule set: where its slots and its metric are among `names`, and which slots
  // each requirement reads.
  std::vector<std::vector<std::size_t>> slots(rule_sets.size());
  std::vector<std::size_t> metric_col(rule_sets.size());
  std::vector<std::vector<std::vector<std::uint8_t>>> reads(rule_sets.size());
  for (std::size_t r = 0; r < rule_sets.size(); ++r) {
    for (const auto& c : rule_sets[r]->columns) slots[r].push_back(index.at(c));
    metric_col[r] =
        index.at(rule_sets[r]->columns[static_cast<std::size_t>(rule_sets[r]->metric_slot)]);
    for (const auto& q : rule_sets[r]->requirements) {
      std::vector<std::uint8_t> used(rule_sets[r]->columns.size(), 0);
      collect_slots(q.condition, used);
      reads[r].push_back(std::move(used));
    }
  }
  ScanStats scan;

  const std::size_t n_batches = data.num_batches();
  std::vector<std::size_t> batch_offset(n_batches + 1, 0);
  for (std::size_t b = 0; b < n_batches; ++b)
    batch_offset[b + 1] = batch_offset[b] + data.batch_rows(b);
  const std::size_t n = batch_offset[n_batches];

  std::vector<RuleSetRows> out(rule_sets.size());
  for (std::size_t r = 0; r < rule_sets.size(); ++r) {
    const std::size_t nq = rule_sets[r]->requirements.size();
    out[r].fails.assign(nq, 0);
    out[r].alone.assign(nq, 0);
    out[r].n_rows = n;
    if (options.keep_rows) {
      out[r].metric.resize(n);
      out[r].flags.resize(n);
    }
    if (options.per_row_detail) {
      out[r].first_failing.resize(n);
      out[r].ids.resize(n);
    }
  }

  const auto threads = static_cast<std::size_t>(
      options.executor != nullptr ? options.executor->threads() : 1);
  std::vector<Worker> workers(threads);
  for (Worker& w : workers) {
    std::size_t max_batch = 0;
    for (std::size_t r = 0; r < rule_sets.size(); ++r) {
      w.programs.emplace_back(*rule_sets[r]);
      w.fails.emplace_back(rule_sets[r]->requirements.size(), 0);
      w.alone.emplace_back(rule_sets[r]->requirements.size(), 0);
      max_batch = std::max(max_batch, w.programs.back().max_batch());
    }
    if (!options.keep_rows) {
      w.flags.resize(max_batch);
      w.gathered.resize(rule_sets.size());
    }
  }
  // Without kept rows, the first batch's flags (and its slot, which holds its metric) are
  // kept until the gather chooser has chosen (the later batches wait for its choice:
  // `gather_pending`).
  const std::size_t first_rows = n_batches > 0 ? batch_offset[1] : 0;
  std::vector<RowVector<std::uint8_t>> first_flags(options.keep_rows ? 0 : rule_sets.size());
  for (RowVector<std::uint8_t>& f : first_flags) f.resize(first_rows);
  std::size_t first_slot = 0;
  std::vector<std::vector<std::uint8_t>> taken(rule_sets.size());  // per rule set, per bin
  std::vector<std::vector<SlotSpan>> spans(rule_sets.size());      // the same, as runs

  // What the statistics decide per batch (per rule set, per requirement; empty:
  // nothing) and which columns each batch leaves unread: known before any data is.
  std::vector<std::vector<std::vector<expr::Truth>>> decided(
      n_batches, std::vector<std::vector<expr::Truth>>(rule_sets.size()));
  std::vector<std::vector<std::uint8_t>> skip(n_batches,
                                              std::vector<std::uint8_t>(names.size(), 0));
  for (std::size_t b = 0; b < n_batches && options.use_statistics; ++b) {
    const auto ranges = data.column_ranges(b, names);
    // A column can stay unread when its range is known (no NaN, no NULL: its input
    // check is vacuous), it is no metric nor the id, and every requirement reading it
    // is decided.
    std::vector<std::uint8_t> needed(names.size(), 0);
    for (std::size_t c = 0; c < names.size(); ++c) needed[c] = !ranges[c].has_value();
    for (std::size_t r = 0; r < rule_sets.size(); ++r) needed[metric_col[r]] = 1;
    if (id_column >= 0) needed[static_cast<std::size_t>(id_column)] = 1;
    for (std::size_t r = 0; r < rule_sets.size(); ++r) {
      std::vector<std::optional<expr::ValueRange>> slot_ranges;
      for (const std::size_t c : slots[r]) slot_ranges.push_back(ranges[c]);
      const auto& reqs = rule_sets[r]->requirements;
      std::vector<expr::Truth> d(reqs.size(), expr::Truth::unknown);
      bool any = false;
      for (std::size_t q = 0; q < reqs.size(); ++q) {
        d[q] = expr::truth_of(reqs[q].condition, slot_ranges);
        any |= d[q] != expr::Truth::unknown;
        scan.decided += d[q] != expr::Truth::unknown;
        if (d[q] != expr::Truth::unknown) continue;
        for (std::size_t s = 0; s < slots[r].size(); ++s) {
          if (reads[r][q][s]) needed[slots[r][s]] = 1;
        }
      }
      if (any) decided[b][r] = std::move(d);
    }
    for (std::size_t c = 0; c < names.size(); ++c) skip[b][c] = needed[c] == 0;
  }
  scan.batches = static_cast<std::int64_t>(n_batches);
  for (std::size_t b = 0; b < n_batches; ++b) {
    for (std::size_t c = 0; c < names.size(); ++c)
      (skip[b][c] ? scan.chunks_skipped : scan.chunks_read)++;
  }
  const std::vector<std::size_t> column_refs = data.resolve(names);
  data.reserve_readers(threads);

  // One pipeline on one pool: every thread takes the first piece of rows ready to
  // evaluate, else decodes the next column chunk in file order. A batch's storage (a
  // slot) is taken when its first chunk is handed out and given back when its last
  // piece is evaluated; as many slots as threads (at least 2) keep every core busy while
  // bounding memory to that many batches of the projected columns. (One more slot was
  // no faster in process and slower as a fresh process: 2.7 MB more fresh memory for
  // the benchmark's 3 columns, dear on virtual machines; docs/benchmarks.md.) No
  // barrier between batches, so a core that finishes early always finds work.
  struct Slot {
    BatchView view;
    std::size_t batch = 0;
    std::size_t chunks_left = 0;  // chunks not yet decoded
    std::size_t pieces_left = 0;  // pieces not yet evaluated
  };
  struct Piece {
    std::size_t slot, begin, end;
  };
  struct Chunk {
    std::size_t batch, column;
  };
  std::vector<Chunk> chunks;
  for (std::size_t b = 0; b < n_batches; ++b) {
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (!skip[b][c]) chunks.push_back({b, c});
    }
  }
  std::vector<Slot> slot_pool(std::min(n_batches, std::max<std::size_t>(2, threads)));
  std::vector<std::size_t> free_slots;
  for (std::size_t i = slot_pool.size(); i-- > 0;) free_slots.push_back(i);
  std::vector<std::ptrdiff_t> slot_of(n_batches, -1);
  std::size_t next_chunk = 0;  // the next chunk to hand out
  std::vector<Piece> ready;    // pieces to evaluate, taken from the front
  std::size_t next_ready = 0;
  std::vector<std::size_t> held;  // decoded batches waiting for the bin scale or the gather choice
  bool scale_known = !options.metric_bins;
  bool gather_pending = !options.keep_rows;  // the chooser has not seen the first batch yet
  bool choose_now = false;                   // the first batch is evaluated: choose
  std::size_t slots_done = 0;                // batches evaluated
  bool stop = false;                         // an error: hand out nothing more
  std::vector<std::exception_ptr> chunk_errors(chunks.size());
  std::exception_ptr eval_error;
  std::mutex mutex, bins_mutex;
  std::condition_variable wake;
  if (names.empty()) slots_done = n_batches;  // nothing to read or evaluate

  if (options.metric_bins) {
    // From the file's statistics when it has them; else from the first batch read.
    std::vector<BinScale> scales;
    for (std::size_t r = 0; r < rule_sets.size(); ++r) {
      const auto b = data.value_bounds(names[metric_col[r]]);
      if (!b) break;
      scales.push_back(BinScale::covering(b->first, b->second));
    }
    if (scales.size() == rule_sets.size()) {
      for (Worker& w : workers) {
        for (const BinScale& sc : scales) w.bins.emplace_back(sc);
      }
      scale_known = true;
    }
  }
  // With the lock held: a batch's evaluation is over.
  const auto finished = [&](std::size_t si) {
    ++slots_done;
    if (gather_pending && slot_pool[si].batch == 0) {
      choose_now = true;  // the slot is given back once the choice is made
      first_slot = si;
      return;
    }
    free_slots.push_back(si);
  };
  // With the lock held: makes a decoded batch's pieces ready (all of them at once, in
  // row order).
  const auto publish = [&](std::size_t si) {
    Slot& slot = slot_pool[si];
    for (std::size_t a = 0; a < slot.view.rows; a += kPieceRows) {
      ready.push_back({si, a, std::min(slot.view.rows, a + kPieceRows)});
      ++slot.pieces_left;
    }
    if (slot.pieces_left == 0) finished(si);  // an empty batch
  };
  // With the lock held: publishes the held batches that may now be evaluated. The first
  // batch needs the bins' scale; the others also the gather choice, made from it.
  const auto release_held = [&] {
    std::size_t kept = 0;
    for (const std::size_t h : held) {
      if (scale_known && (!gather_pending || slot_pool[h].batch == 0)) {
        publish(h);
      } else {
        held[kept++] = h;
      }
    }
    held.resize(kept);
  };
  // With the lock held: a batch's last chunk is decoded.
  const auto decoded = [&](std::size_t si) {
    held.push_back(si);
    if (!scale_known && slot_pool[si].batch == 0) {
      // The first batch sets the bins' scale; the batches decoded before it wait.
      const BatchView& v = slot_pool[si].view;
      for (std::size_t r = 0; r < rule_sets.size(); ++r) {
        const BinScale sc = metric_scale(v, metric_col[r]);
        for (Worker& w : workers) w.bins.emplace_back(sc);
      }
      scale_known = true;
    }
    release_held();
  };
  // Without the lock, by the one thread that set choose_now: the chooser sees the first
  // batch's bins, then that batch's rows in the chosen bins are gathered (the later
  // batches gather theirs while they are evaluated). The workers' counts are the first
  // batch's alone then: no later batch has been evaluated, and none is until this ends.
  const auto choose = [&](Worker& w) {
    std::vector<MetricBins> first(rule_sets.size());
    for (std::size_t r = 0; r < rule_sets.size(); ++r) {
      for (const Worker& other : workers) other.bins[r].add_into(first[r]);
    }
    const std::vector<std::vector<KeyRange>> ranges = options.gather(first);
    if (ranges.size() != rule_sets.size()) {
      throw std::logic_error("evaluate: the gather chooser must give every rule set its ranges");
    }
    const BatchView& view = slot_pool[first_slot].view;
    for (std::size_t r = 0; r < rule_sets.size(); ++r) {
      taken[r] = bins_reached(w.bins[r].scale(), ranges[r]);
      spans[r] = slot_spans(taken[r]);
      // The metric as decoded: only the rows the flags call valid are read.
      gather_rows(w.bins[r].scale(), view.values[metric_col[r]], first_flags[r].data(), first_rows,
                  spans[r], w.gathered[r]);
      first_flags[r] = {};
      // Room, in every worker, for its share of the rows the first batch suggests the
      // scan will gather (a quarter more): their vectors then grow rarely, if ever, and
      // growing copies into fresh memory.
      if (first_rows == 0) continue;
      const double share = static_cast<double>(w.gathered[r].values.size()) /
                           static_cast<double>(first_rows) * static_cast<double>(n - first_rows) /
                           static_cast<double>(workers.size());
      const auto room = static_cast<std::size_t>(1.25 * share);
      for (Worker& other : workers) {
        GatheredRows& g = other.gathered[r];
        g.values.reserve(g.values.size() + room);
        g.slots.reserve(g.slots.size() + room);
      }
    }
  };
  // With the lock held (taken by `lock`): runs the choice when it is due, then lets the
  // later batches go.
  const auto choose_if_due = [&](Worker& w, std::unique_lock<std::mutex>& lock) {
    if (!choose_now) return;
    choose_now = false;
    lock.unlock();
    choose(w);
    lock.lock();
    gather_pending = false;
    free_slots.push_back(first_slot);
    release_held();
    wake.notify_all();
  };
  // choose_if_due; an error in it stops the scan like any other (false).
  const auto choose_or_stop = [&](Worker& w, std::unique_lock<std::mutex>& lock) {
    try {
      choose_if_due(w, lock);
      return true;
    } catch (...) {
      if (!lock.owns_lock()) lock.lock();
      if (!eval_error) eval_error = std::current_exception();
      stop = true;
      wake.notify_all();
      return false;
    }
  };

  const auto work = [&](std::size_t t) {
    Worker& w = workers[t];
    expr::BatchInput in;
    std::unique_lock lock(mutex);
    for (;;) {
      if (stop || slots_done == n_batches) break;
      if (next_ready < ready.size()) {
        const Piece piece = ready[next_ready++];
        Slot& slot = slot_pool[piece.slot];
        lock.unlock();
        try {
          const BatchView& view = slot.view;
          const std::size_t b = slot.batch;
          const std::size_t base = batch_offset[b];
          for (std::size_t r = 0; r < rule_sets.size(); ++r) {
            expr::Program& prog = w.programs[r];
            for (std::size_t start = piece.begin; start < piece.end; start += prog.max_batch()) {
              const std::size_t rows = std::min(prog.max_batch(), piece.end - start);
              in.rows = rows;
              in.columns.clear();
              in.validity.clear();
              for (const std::size_t k : slots[r]) {
                in.columns.push_back(view.values[k] != nullptr ? view.values[k] + start : nullptr);
                in.validity.push_back(view.validity[k] != nullptr ? view.validity[k] + start
                                                                  : nullptr);
              }
              prog.run(in, w.result, decided[b][r]);
              // The row outputs: kept, or flags in scratch (the first batch's kept for the
              // chooser) beside the metric as decoded (the bins read only the valid rows).
              const double* metric = view.values[metric_col[r]] + start;
              double* m = nullptr;
              std::uint8_t* f = w.flags.data();
              if (options.keep_rows) {
                m = out[r].metric.data() + base + start;
                f = out[r].flags.data() + base + start;
              } else if (b == 0) {
                f = first_flags[r].data() + start;
              }
              record(w.result, rows, metric, m, f, base + start, view, start, id_column,
                     static_cast<std::int64_t>(base), options.per_row_detail, out[r], w.fails[r],
                     w.alone[r], w.n_failed);
              const double* binned = m != nullptr ? m : metric;
              if (!options.metric_bins) continue;
              if (!options.keep_rows && b != 0) {
                w.bins[r].add(binned, f, rows, spans[r], &w.gathered[r]);
              } else {
                w.bins[r].add(binned, f, rows);
              }
            }
          }
          w.rows_binned += piece.end - piece.begin;
          if (w.rows_binned >= kFlushRows) {  // the 32-bit bin counts must not overflow
            std::lock_guard bins_lock(bins_mutex);
            for (std::size_t r = 0; r < w.bins.size(); ++r) w.bins[r].flush_into(out[r].bins);
            w.rows_binned = 0;
          }
          lock.lock();
        } catch (...) {
          lock.lock();
          if (!eval_error) eval_error = std::current_exception();
          stop = true;
          wake.notify_all();
          break;
        }
        if (--slot.pieces_left == 0) {
          finished(piece.slot);
          wake.notify_all();
        }
        if (!choose_or_stop(w, lock)) break;
        continue;
      }
      if (next_chunk < chunks.size()) {
        const Chunk chunk = chunks[next_chunk];
        std::ptrdiff_t si = slot_of[chunk.batch];
        if (si < 0) {
          if (free_slots.empty()) {
            wake.wait(lock);
            continue;
          }
          si = static_cast<std::ptrdiff_t>(free_slots.back());
          free_slots.pop_back();
          slot_of[chunk.batch] = si;
          Slot& slot = slot_pool[static_cast<std::size_t>(si)];
          slot.batch = chunk.batch;
          slot.pieces_left = 0;
          slot.chunks_left = 0;
          for (std::size_t c = 0; c < names.size(); ++c)
            slot.chunks_left += skip[chunk.batch][c] == 0;
          data.begin_view(chunk.batch, names.size(), slot.view);
        }
        const std::size_t chunk_no = next_chunk++;
        Slot& slot = slot_pool[static_cast<std::size_t>(si)];
        lock.unlock();
        try {
          data.read_column(chunk.batch, column_refs[chunk.column], chunk.column, slot.view, t);
        } catch (...) {
          lock.lock();
          chunk_errors[chunk_no] = std::current_exception();
          stop = true;
          wake.notify_all();
          break;
        }
        lock.lock();
        if (--slot.chunks_left == 0) {
          decoded(static_cast<std::size_t>(si));
          wake.notify_all();
        }
        if (!choose_or_stop(w, lock)) break;  // an empty first batch is finished when published
        continue;
      }
      wake.wait(lock);
    }
  };
  if (n_batches > 0 && options.executor != nullptr) {
    options.executor->parallel_for(threads, work);
  } else if (n_batches > 0) {
    work(0);
  }
  // The first failing chunk in file order decides the error, whatever the timing: the
  // chunks before it were all handed out before it, and each runs to its end.
  for (const std::exception_ptr& e : chunk_errors) {
    if (e) std::rethrow_exception(e);
  }
  if (eval_error) std::rethrow_exception(eval_error);
  for (Worker& w : workers) {
    for (std::size_t r = 0; r < w.bins.size(); ++r) w.bins[r].flush_into(out[r].bins);
  }
  if (!options.keep_rows) {
    // The gathered rows, a part per worker.
    for (std::size_t r = 0; r < rule_sets.size(); ++r) {
      GatheredBins& g = out[r].gathered;
      g.taken = std::move(taken[r]);
      if (g.taken.empty()) g.taken.assign(kMetricBins + 1, 0);  // no batch: nothing to gather
      for (Worker& w : workers) g.parts.push_back(std::move(w.gathered[r]));
    }
  }
  if (options.metric_bins && n_batches == 0) {
    for (std::size_t r = 0; r < rule_sets.size(); ++r)
      MetricBinCounter(BinScale{}).flush_into(out[r].bins);
  }
  for (const Worker& w : workers) {
    for (std::size_t r = 0; r < rule_sets.size(); ++r) {
      for (std::size_t q = 0; q < w.fails[r].size(); ++q) {
        out[r].fails[q] += w.fails[r][q];
        out[r].alone[q] += w.alone[r][q];
      }
    }
  }
  if (options.stats != nullptr) *options.stats = scan;
  return out;
}

}  // namespace mountscreen::screen
