#include "engine/screen/scan_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

#include "engine/exec/executor.hpp"
#include "engine/expr/ranges.hpp"

namespace mountscreen::screen {

namespace {

// Rows one worker evaluates at a time: large enough to amortise the hand-out, small
// enough that one big row group still keeps every core busy.
constexpr std::size_t kPieceRows = 16384;

// A worker's 32-bit bin counts are added into the totals before they could overflow.
constexpr std::size_t kFlushRows = std::size_t{1} << 31;

void collect_slots(const expr::BoundExpr& e, std::vector<std::uint8_t>& used) {
  if (e.op == expr::Op::column) used[static_cast<std::size_t>(e.slot)] = 1;
  for (const auto& a : e.args) collect_slots(a, used);
}

// The metric's bin scale from the values of one batch, when the file's statistics give
// none (values beyond that range share the edge bins: still exact).
BinScale metric_scale(const io::BatchView& view, std::size_t column) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  if (const double* v = view.values[column]) {
    for (std::size_t i = 0; i < view.rows; ++i) {
      lo = std::min(lo, v[i]);  // NaN never wins either comparison
      hi = std::max(hi, v[i]);
    }
  }
  return lo <= hi ? BinScale::covering(lo, hi) : BinScale{};
}

// Per row of one program batch: the metric (NaN for an invalid row) when kept, and the
// flags.
void record_rows(const expr::BatchOutput& res, std::size_t n, const double* metric, double* m,
                 std::uint8_t* flags) {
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
}

// A requirement fails a valid row that it does not pass; it alone excludes the row when
// no other requirement fails it. `n_failed`: scratch, per row.
void count_failures(const expr::BatchOutput& res, std::size_t n, std::vector<std::int64_t>& fails,
                    std::vector<std::int64_t>& alone, std::vector<std::uint16_t>& n_failed) {
  const std::uint8_t* valid = res.valid.data();
  const std::size_t nq = res.passes.size();
  if (nq == 1) {  // a lone requirement alone excludes every row it fails
    const std::uint8_t* p = res.passes[0].data();
    std::uint32_t f = 0;
    for (std::size_t i = 0; i < n; ++i) f += static_cast<std::uint8_t>(valid[i] & (p[i] ^ 1U));
    fails[0] += f;
    alone[0] += f;
    return;
  }
  if (nq == 0) return;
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

}  // namespace

ScanPipeline::ScanPipeline(const std::vector<const expr::RuleSet*>& rule_sets,
                           const io::Dataset& data, EvaluateOptions options)
    : rule_sets_(rule_sets), data_(data), options_(std::move(options)) {
  if (!options_.keep_rows &&
      (!options_.metric_bins || !options_.gather || options_.per_row_detail)) {
    throw std::logic_error(
        "evaluate: without kept rows, metric bins and a gather chooser are needed, and no "
        "per-row detail");
  }
  threads_ =
      static_cast<std::size_t>(options_.executor != nullptr ? options_.executor->threads() : 1);
}

ScanPipeline::~ScanPipeline() = default;

std::vector<RuleSetRows> ScanPipeline::run() {
  if (ran_) throw std::logic_error("ScanPipeline::run: a pipeline runs once");
  ran_ = true;
  plan();
  allocate_outputs();
  make_workers();
  const std::size_t n_batches = data_.num_batches();
  if (n_batches > 0 && options_.executor != nullptr) {
    options_.executor->parallel_for(threads_, [this](std::size_t t) { work(t); });
  } else if (n_batches > 0) {
    work(0);
  }
  return reduce();
}

// ---- plan ----

void ScanPipeline::plan() {
  plan_columns();
  const std::size_t n_batches = data_.num_batches();
  plan_.batch_offset.assign(n_batches + 1, 0);
  for (std::size_t b = 0; b < n_batches; ++b)
    plan_.batch_offset[b + 1] = plan_.batch_offset[b] + data_.batch_rows(b);
  n_rows_ = plan_.batch_offset[n_batches];
  plan_.decided.assign(n_batches, std::vector<std::vector<expr::Truth>>(rule_sets_.size()));
  plan_.skip.assign(n_batches, std::vector<std::uint8_t>(plan_.names.size(), 0));
  if (options_.use_statistics) plan_statistics();
  plan_.stats.batches = static_cast<std::int64_t>(n_batches);
  for (std::size_t b = 0; b < n_batches; ++b) {
    for (std::size_t c = 0; c < plan_.names.size(); ++c) {
      if (plan_.skip[b][c] != 0) {
        ++plan_.stats.chunks_skipped;
      } else {
        ++plan_.stats.chunks_read;
        plan_.chunks.push_back({b, c});
      }
    }
  }
  column_refs_ = data_.resolve(plan_.names);
}

// The union of the columns every rule set reads, and where each rule set's slots and
// metric are in it.
void ScanPipeline::plan_columns() {
  std::map<std::string, std::size_t> index;
  const auto want = [&](const std::string& n) {
    if (index.emplace(n, plan_.names.size()).second) plan_.names.push_back(n);
  };
  for (const auto* rs : rule_sets_) {
    for (const auto& c : rs->columns) want(c);
  }
  if (options_.per_row_detail && data_.has_column("id")) {
    want("id");
    plan_.id_column = static_cast<int>(index.at("id"));
  }
  plan_.column_of_slot.resize(rule_sets_.size());
  plan_.metric_column.resize(rule_sets_.size());
  for (std::size_t r = 0; r < rule_sets_.size(); ++r) {
    const expr::RuleSet& rs = *rule_sets_[r];
    for (const auto& c : rs.columns) plan_.column_of_slot[r].push_back(index.at(c));
    plan_.metric_column[r] = index.at(rs.columns[static_cast<std::size_t>(rs.metric_slot)]);
  }
}

// Per batch: the requirements its statistics decide, and the columns it can leave unread.
// A column can stay unread when its range is known (no NaN, no NULL: its input check is
// vacuous), it is no metric nor the id, and every requirement reading it is decided.
void ScanPipeline::plan_statistics() {
  // Per rule set, per requirement: which slots it reads.
  std::vector<std::vector<std::vector<std::uint8_t>>> reads(rule_sets_.size());
  for (std::size_t r = 0; r < rule_sets_.size(); ++r) {
    for (const auto& q : rule_sets_[r]->requirements) {
      std::vector<std::uint8_t> used(rule_sets_[r]->columns.size(), 0);
      collect_slots(q.condition, used);
      reads[r].push_back(std::move(used));
    }
  }
  const std::vector<std::string>& names = plan_.names;
  for (std::size_t b = 0; b < plan_.decided.size(); ++b) {
    const auto ranges = data_.column_ranges(b, names);
    std::vector<std::uint8_t> needed(names.size(), 0);
    for (std::size_t c = 0; c < names.size(); ++c) needed[c] = !ranges[c].has_value();
    for (const std::size_t c : plan_.metric_column) needed[c] = 1;
    if (plan_.id_column >= 0) needed[static_cast<std::size_t>(plan_.id_column)] = 1;
    for (std::size_t r = 0; r < rule_sets_.size(); ++r) {
      const std::vector<std::size_t>& columns = plan_.column_of_slot[r];
      std::vector<std::optional<expr::ValueRange>> slot_ranges;
      for (const std::size_t c : columns) {
        if (ranges[c]) {
          slot_ranges.push_back(expr::ValueRange{ranges[c]->lo, ranges[c]->hi, false});
        } else {
          slot_ranges.emplace_back();
        }
      }
      const auto& reqs = rule_sets_[r]->requirements;
      std::vector<expr::Truth> d(reqs.size(), expr::Truth::unknown);
      bool any = false;
      for (std::size_t q = 0; q < reqs.size(); ++q) {
        d[q] = expr::truth_of(reqs[q].condition, slot_ranges);
        if (d[q] != expr::Truth::unknown) {
          any = true;
          ++plan_.stats.decided;
          continue;
        }
        for (std::size_t s = 0; s < columns.size(); ++s) {
          if (reads[r][q][s] != 0) needed[columns[s]] = 1;
        }
      }
      if (any) plan_.decided[b][r] = std::move(d);
    }
    for (std::size_t c = 0; c < names.size(); ++c) plan_.skip[b][c] = needed[c] == 0;
  }
}

void ScanPipeline::allocate_outputs() {
  out_.resize(rule_sets_.size());
  for (std::size_t r = 0; r < rule_sets_.size(); ++r) {
    const std::size_t nq = rule_sets_[r]->requirements.size();
    out_[r].fails.assign(nq, 0);
    out_[r].alone.assign(nq, 0);
    out_[r].n_rows = n_rows_;
    if (options_.keep_rows) {
      out_[r].metric.resize(n_rows_);
      out_[r].flags.resize(n_rows_);
    }
    if (options_.per_row_detail) {
      out_[r].first_failing.resize(n_rows_);
      out_[r].ids.resize(n_rows_);
    }
  }
  if (!options_.keep_rows) {
    // The first batch's flags are kept until the gather chooser has chosen.
    const std::size_t first_rows = plan_.batch_offset.size() > 1 ? plan_.batch_offset[1] : 0;
    first_flags_.resize(rule_sets_.size());
    for (RowVector<std::uint8_t>& f : first_flags_) f.resize(first_rows);
    chosen_.resize(rule_sets_.size());
    spans_.resize(rule_sets_.size());
  }
}

void ScanPipeline::make_workers() {
  workers_.resize(threads_);
  for (Worker& w : workers_) {
    std::size_t max_batch = 0;
    for (const expr::RuleSet* rs : rule_sets_) {
      w.programs.emplace_back(*rs);
      w.failures.push_back({std::vector<std::int64_t>(rs->requirements.size(), 0),
                            std::vector<std::int64_t>(rs->requirements.size(), 0)});
      max_batch = std::max(max_batch, w.programs.back().max_batch());
    }
    if (!options_.keep_rows) {
      w.flags.resize(max_batch);
      w.gathered.resize(rule_sets_.size());
    }
  }
  const std::size_t n_batches = data_.num_batches();
  data_.reserve_readers(threads_);
  // As many buffers as threads (at least 2) keep every core busy while bounding memory.
  s_.buffers.resize(std::min(n_batches, std::max<std::size_t>(2, threads_)));
  for (std::size_t i = s_.buffers.size(); i-- > 0;) s_.free_buffers.push_back(i);
  s_.buffer_of.assign(n_batches, -1);
  s_.chunk_errors.resize(plan_.chunks.size());
  s_.scale_known = !options_.metric_bins;
  s_.gather_pending = !options_.keep_rows;
  s_.choice_at = options_.keep_rows ? n_batches : 1;
  if (plan_.names.empty()) s_.batches_done = n_batches;  // nothing to read or evaluate
  if (options_.metric_bins) set_scale_from_file();
}

// The bins' scale from the file's statistics when it has them for every metric; else
// the first batch read sets it (batch_decoded).
void ScanPipeline::set_scale_from_file() {
  std::vector<BinScale> scales;
  for (std::size_t r = 0; r < plan_.metric_column.size(); ++r) {
    const auto b = options_.metric_bounds.empty()
                       ? data_.value_bounds(plan_.names[plan_.metric_column[r]])
                       : options_.metric_bounds.at(r);
    if (!b && !options_.scale_without_data) return;
    scales.push_back(b ? BinScale::covering(b->first, b->second) : BinScale{});
  }
  for (Worker& w : workers_) {
    for (const BinScale& sc : scales) w.bins.emplace_back(sc);
  }
  s_.scale_known = true;
}

// ---- the work loop ----

void ScanPipeline::work(std::size_t thread) {
  Worker& w = workers_[thread];
  std::unique_lock lock(s_.mutex);
  while (!s_.stop && s_.batches_done < plan_.decided.size()) {
    if (options_.executor != nullptr && options_.executor->stop_requested()) {
      stop_with(std::make_exception_ptr(exec::Cancelled()));
      break;
    }
    if (s_.next_ready < s_.ready.size()) {
      evaluate_next_piece(w, lock);
    } else if (s_.next_chunk >= plan_.chunks.size() || !read_chunk(thread, lock)) {
      s_.wake.wait(lock);  // nothing to do until a batch is decoded or a buffer freed
      continue;
    }
    choose_if_due(w, lock);
  }
}

void ScanPipeline::stop_with(std::exception_ptr error) {
  if (!s_.other_error) s_.other_error = std::move(error);
  s_.stop = true;
  s_.wake.notify_all();
}

// Reads the next chunk in file order, taking a buffer for its batch when it is the
// batch's first; false (nothing done) when no buffer is free.
bool ScanPipeline::read_chunk(std::size_t thread, std::unique_lock<std::mutex>& lock) {
  const Plan::Chunk chunk = plan_.chunks[s_.next_chunk];
  if (s_.buffer_of[chunk.batch] < 0) {
    if (s_.free_buffers.empty()) return false;
    const std::size_t bi = s_.free_buffers.back();
    s_.free_buffers.pop_back();
    s_.buffer_of[chunk.batch] = static_cast<std::ptrdiff_t>(bi);
    Buffer& fresh = s_.buffers[bi];
    fresh.batch = chunk.batch;
    fresh.pieces_left = 0;
    fresh.chunks_left = 0;
    for (const std::uint8_t skipped : plan_.skip[chunk.batch]) fresh.chunks_left += skipped == 0;
    data_.begin_view(chunk.batch, plan_.names.size(), fresh.view);
  }
  const auto bi = static_cast<std::size_t>(s_.buffer_of[chunk.batch]);
  Buffer& buffer = s_.buffers[bi];
  const std::size_t chunk_no = s_.next_chunk++;
  lock.unlock();
  try {
    data_.read_column(chunk.batch, column_refs_[chunk.column], chunk.column, buffer.view, thread);
  } catch (...) {
    lock.lock();
    s_.chunk_errors[chunk_no] = std::current_exception();
    s_.stop = true;
    s_.wake.notify_all();
    return true;
  }
  lock.lock();
  if (--buffer.chunks_left == 0) {
    batch_decoded(bi);
    s_.wake.notify_all();
  }
  return true;
}

void ScanPipeline::evaluate_next_piece(Worker& w, std::unique_lock<std::mutex>& lock) {
  const Piece piece = s_.ready[s_.next_ready++];
  lock.unlock();
  try {
    evaluate_piece(w, piece);
  } catch (...) {
    lock.lock();
    stop_with(std::current_exception());
    return;
  }
  lock.lock();
  if (--s_.buffers[piece.buffer].pieces_left == 0) {
    batch_evaluated(piece.buffer);
    s_.wake.notify_all();
  }
}

// Runs the gather choice when it is due (without the lock), then lets the batches up to
// the next choice go.
void ScanPipeline::choose_if_due(Worker& w, std::unique_lock<std::mutex>& lock) {
  // A loop: empty batches published below may reach the next choice at once.
  while (s_.choose_now && !s_.stop) {
    s_.choose_now = false;
    const bool first = s_.gather_pending;
    lock.unlock();
    try {
      if (first) {
        choose_gather(w);
      } else {
        narrow_gather();
      }
    } catch (...) {
      lock.lock();
      stop_with(std::current_exception());
      return;
    }
    lock.lock();
    if (first) s_.free_buffers.push_back(s_.first_buffer);
    s_.gather_pending = false;
    s_.choice_at *= 2;
    release_waiting();
    s_.wake.notify_all();
  }
}

// ---- the batches' progress (with the lock held) ----

void ScanPipeline::batch_decoded(std::size_t buffer) {
  s_.waiting.push_back(buffer);
  if (!s_.scale_known && s_.buffers[buffer].batch == 0) {
    // The first batch sets the bins' scale; the batches decoded before it wait.
    for (const std::size_t c : plan_.metric_column) {
      const BinScale sc = metric_scale(s_.buffers[buffer].view, c);
      for (Worker& w : workers_) w.bins.emplace_back(sc);
    }
    s_.scale_known = true;
  }
  release_waiting();
}

// Publishes the waiting batches that may now be evaluated: every batch needs the bins'
// scale; without kept rows, a batch from Schedule::choice_at on also the gather choice
// made from the batches before it.
void ScanPipeline::release_waiting() {
  std::size_t kept = 0;
  for (const std::size_t h : s_.waiting) {
    if (s_.scale_known && s_.buffers[h].batch < s_.choice_at) {
      publish(h);
    } else {
      s_.waiting[kept++] = h;
    }
  }
  s_.waiting.resize(kept);
}

// Makes a decoded batch's pieces ready, all at once, in row order.
void ScanPipeline::publish(std::size_t buffer) {
  Buffer& b = s_.buffers[buffer];
  for (std::size_t a = 0; a < b.view.rows; a += kPieceRows) {
    s_.ready.push_back({buffer, a, std::min(b.view.rows, a + kPieceRows)});
    ++b.pieces_left;
  }
  if (b.pieces_left == 0) batch_evaluated(buffer);  // an empty batch
}

void ScanPipeline::batch_evaluated(std::size_t buffer) {
  ++s_.batches_done;
  // Every batch before choice_at is evaluated, and no later one: choose (the first
  // time whatever is left, then only while batches are left).
  if (s_.batches_done == s_.choice_at &&
      (s_.gather_pending || s_.choice_at < plan_.decided.size())) {
    s_.choose_now = true;
    if (s_.gather_pending) {  // batch 0's: given back once the first choice is made
      s_.first_buffer = buffer;
      return;
    }
  }
  s_.free_buffers.push_back(buffer);
}

// ---- evaluation (without the lock) ----

void ScanPipeline::evaluate_piece(Worker& w, const Piece& piece) {
  const Buffer& buffer = s_.buffers[piece.buffer];
  const io::BatchView& view = buffer.view;
  const std::size_t batch = buffer.batch;
  for (std::size_t r = 0; r < rule_sets_.size(); ++r) {
    const std::size_t step = w.programs[r].max_batch();
    const double* metric = view.values[plan_.metric_column[r]];
    for (std::size_t start = piece.begin; start < piece.end; start += step) {
      const std::size_t rows = std::min(step, piece.end - start);
      run_program(w, r, batch, view, start, rows);
      const RowSink sink = sink_for(w, r, batch, start);
      record_rows(w.result, rows, metric + start, sink.metric, sink.flags);
      count_failures(w.result, rows, w.failures[r].fails, w.failures[r].alone, w.n_failed);
      if (options_.per_row_detail) record_detail(w.result, r, batch, view, start, rows);
      if (options_.metric_bins) bin_rows(w, r, batch, metric + start, sink, rows);
    }
  }
  w.rows_binned += piece.end - piece.begin;
  if (w.rows_binned >= kFlushRows) {  // the 32-bit bin counts must not overflow
    std::lock_guard bins_lock(bins_mutex_);
    for (std::size_t r = 0; r < w.bins.size(); ++r) w.bins[r].flush_into(out_[r].bins);
    w.rows_binned = 0;
  }
}

// Rule set r's program over rows [start, start + rows) of a batch; into w.result.
void ScanPipeline::run_program(Worker& w, std::size_t r, std::size_t batch,
                               const io::BatchView& view, std::size_t start, std::size_t rows) {
  expr::BatchInput& in = w.input;
  in.rows = rows;
  in.columns.clear();
  in.validity.clear();
  for (const std::size_t k : plan_.column_of_slot[r]) {
    in.columns.push_back(view.values[k] != nullptr ? view.values[k] + start : nullptr);
    in.validity.push_back(view.validity[k] != nullptr ? view.validity[k] + start : nullptr);
  }
  w.programs[r].run(in, w.result, plan_.decided[batch][r]);
}

// The row outputs: kept, or flags in scratch (the first batch's kept for the chooser)
// beside the metric as decoded (the bins read only the valid rows).
ScanPipeline::RowSink ScanPipeline::sink_for(Worker& w, std::size_t r, std::size_t batch,
                                             std::size_t start) {
  if (options_.keep_rows) {
    const std::size_t row = plan_.batch_offset[batch] + start;
    return {out_[r].metric.data() + row, out_[r].flags.data() + row};
  }
  if (batch == 0) return {nullptr, first_flags_[r].data() + start};
  return {nullptr, w.flags.data()};
}

// Per row: the first requirement it fails (-1: none, or invalid) and its id.
void ScanPipeline::record_detail(const expr::BatchOutput& res, std::size_t r, std::size_t batch,
                                 const io::BatchView& view, std::size_t start, std::size_t rows) {
  const std::size_t base = plan_.batch_offset[batch];
  const double* ids =
      plan_.id_column >= 0 ? view.values[static_cast<std::size_t>(plan_.id_column)] : nullptr;
  RuleSetRows& out = out_[r];
  for (std::size_t i = 0; i < rows; ++i) {
    int first = -1;
    if (res.valid[i] != 0) {
      for (std::size_t q = 0; q < res.passes.size(); ++q) {
        if (res.passes[q][i] == 0) {
          first = static_cast<int>(q);
          break;
        }
      }
    }
    out.first_failing[base + start + i] = first;
    out.ids[base + start + i] = ids != nullptr ? static_cast<std::int64_t>(ids[start + i])
                                               : static_cast<std::int64_t>(base + start + i);
  }
}

// Counts the valid rows per metric bin; without kept rows, a batch after the first also
// gathers the rows of the chosen bins (the first batch's are gathered by the choice).
void ScanPipeline::bin_rows(Worker& w, std::size_t r, std::size_t batch, const double* metric,
                            const RowSink& sink, std::size_t rows) {
  const double* binned = sink.metric != nullptr ? sink.metric : metric;
  if (!options_.keep_rows && batch != 0) {
    w.bins[r].add(binned, sink.flags, rows, spans_[r], &w.gathered[r]);
  } else {
    w.bins[r].add(binned, sink.flags, rows);
  }
}

// The bins of every row evaluated so far, per rule set (no piece is being evaluated).
std::vector<MetricBins> ScanPipeline::bins_so_far() const {
  std::vector<MetricBins> bins(rule_sets_.size());
  for (std::size_t r = 0; r < rule_sets_.size(); ++r) {
    bins[r] = out_[r].bins;  // the overflow flushes
    for (const Worker& w : workers_) w.bins[r].add_into(bins[r]);
  }
  return bins;
}

std::vector<std::vector<KeyRange>> ScanPipeline::ranges_from(const std::vector<MetricBins>& bins) {
  std::vector<std::vector<KeyRange>> ranges = options_.gather(bins);
  if (ranges.size() != rule_sets_.size()) {
    throw std::logic_error("evaluate: the gather chooser must give every rule set its ranges");
  }
  return ranges;
}

// By the one thread that found the first choice due: the chooser sees the first batch's
// bins, then that batch's rows in the chosen bins are gathered. The workers' counts are
// the first batch's alone then: no later batch has been evaluated, and none is until
// this ends (the same holds at every later choice for the batches before choice_at).
void ScanPipeline::choose_gather(Worker& w) {
  const std::vector<std::vector<KeyRange>> ranges = ranges_from(bins_so_far());
  const io::BatchView& view = s_.buffers[s_.first_buffer].view;
  const std::size_t first_rows = plan_.batch_offset[1];
  for (std::size_t r = 0; r < rule_sets_.size(); ++r) {
    chosen_[r] = bins_reached(w.bins[r].scale(), ranges[r]);
    spans_[r] = cell_spans(chosen_[r]);
    // The metric as decoded: only the rows the flags call valid are read.
    gather_rows(w.bins[r].scale(), view.values[plan_.metric_column[r]], first_flags_[r].data(),
                first_rows, spans_[r], w.gathered[r]);
    first_flags_[r] = {};
    // Room, in every worker, for its share of the most rows the scan will keep (a
    // quarter more): their vectors then grow rarely, if ever (growing copies into fresh
    // memory), and the room not used is never touched. A choice from m rows keeps a
    // share of the rows that shrinks as 1 / sqrt(m) (estimate_rank_keys), so the rows
    // kept peak just before the last choice at about sqrt(2 N / m) times batch 0's.
    if (first_rows == 0) continue;
    const double most =
        static_cast<double>(w.gathered[r].values.size()) *
        std::sqrt(2.0 * static_cast<double>(n_rows_) / static_cast<double>(first_rows));
    const auto room = static_cast<std::size_t>(1.25 * most / static_cast<double>(workers_.size()));
    for (Worker& other : workers_) {
      GatheredRows& g = other.gathered[r];
      g.values.reserve(g.values.size() + room);
      g.cells.reserve(g.cells.size() + room);
    }
  }
}

// By the one thread that found a later choice due (the batches evaluated have doubled
// since the last): the chooser sees the bins of every batch before Schedule::choice_at,
// a larger sample than the last choice's, so its ranges are narrower. A bin stays
// chosen only while every choice reaches it (so a chosen bin holds all its rows), and
// the gathered rows of the bins dropped are dropped (read again if a result needs
// them): the kept rows follow the ranges of the latest sample, whose share of the rows
// shrinks as the sample grows, instead of the first batch's share of every row.
void ScanPipeline::narrow_gather() {
  const std::vector<MetricBins> bins = bins_so_far();
  const std::vector<std::vector<KeyRange>> ranges = ranges_from(bins);
  for (std::size_t r = 0; r < rule_sets_.size(); ++r) {
    const std::vector<std::uint8_t> reached = bins_reached(bins[r].scale, ranges[r]);
    std::vector<std::uint8_t>& chosen = chosen_[r];
    for (std::size_t b = 0; b < chosen.size(); ++b) chosen[b] &= reached[b];
    spans_[r] = cell_spans(chosen);
    for (Worker& w : workers_) {
      GatheredRows& g = w.gathered[r];
      std::size_t kept = 0;
      for (std::size_t i = 0; i < g.values.size(); ++i) {
        g.values[kept] = g.values[i];
        g.cells[kept] = g.cells[i];
        kept += chosen[g.cells[i] >> 1];
      }
      g.values.resize(kept);
      g.cells.resize(kept);
    }
  }
}

// ---- reduce ----

std::vector<RuleSetRows> ScanPipeline::reduce() {
  for (const std::exception_ptr& e : s_.chunk_errors) {
    if (e) std::rethrow_exception(e);
  }
  if (s_.other_error) std::rethrow_exception(s_.other_error);
  for (Worker& w : workers_) {
    for (std::size_t r = 0; r < w.bins.size(); ++r) w.bins[r].flush_into(out_[r].bins);
  }
  const bool no_batch = plan_.decided.empty();
  if (options_.metric_bins && no_batch) {
    for (RuleSetRows& o : out_) MetricBinCounter(BinScale{}).flush_into(o.bins);
  }
  for (std::size_t r = 0; r < rule_sets_.size(); ++r) {
    if (!options_.keep_rows) {
      // The gathered rows, a part per worker.
      GatheredBins& g = out_[r].gathered;
      g.complete = std::move(chosen_[r]);
      if (g.complete.empty()) g.complete.assign(kMetricBins + 1, 0);  // nothing was chosen
      for (Worker& w : workers_) g.parts.push_back(std::move(w.gathered[r]));
    }
    for (const Worker& w : workers_) {
      for (std::size_t q = 0; q < w.failures[r].fails.size(); ++q) {
        out_[r].fails[q] += w.failures[r].fails[q];
        out_[r].alone[q] += w.failures[r].alone[q];
      }
    }
  }
  if (options_.stats != nullptr) *options_.stats = plan_.stats;
  return std::move(out_);
}

}  // namespace mountscreen::screen
