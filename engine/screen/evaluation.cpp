#include "engine/screen/evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <thread>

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
};

// The metric's bin scale: from the file's statistics when it has them, else from the
// first batches read (values beyond that range share the edge bins: still exact).
BinScale metric_scale(const Dataset& data, const std::string& name,
                      const std::vector<BatchView>& views, std::size_t count, std::size_t column) {
  if (const auto b = data.value_bounds(name)) return BinScale::covering(b->first, b->second);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t k = 0; k < count; ++k) {
    const double* v = views[k].values[column];
    if (v == nullptr) continue;
    for (std::size_t i = 0; i < views[k].rows; ++i) {
      lo = std::min(lo, v[i]);  // NaN never wins either comparison
      hi = std::max(hi, v[i]);
    }
  }
  return lo <= hi ? BinScale::covering(lo, hi) : BinScale{};
}

// Turns one program batch into the per-row outputs at `rows[offset..)` and the counts.
void record(const expr::BatchOutput& res, std::size_t n, const double* metric, std::size_t offset,
            const BatchView& view, std::size_t view_start, int id_column, std::int64_t row_base,
            bool detail, RuleSetRows& rows, std::vector<std::int64_t>& fails,
            std::vector<std::int64_t>& alone, std::vector<std::uint16_t>& n_failed) {
  const std::uint8_t* valid = res.valid.data();
  const std::uint8_t* included = res.included.data();
  double* m = rows.metric.data() + offset;
  std::uint8_t* flags = rows.flags.data() + offset;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) m[i] = valid[i] != 0 ? metric[i] : kNaN;
  for (std::size_t i = 0; i < n; ++i) {
    flags[i] = static_cast<std::uint8_t>((valid[i] != 0 ? kValid : 0) |
                                         (included[i] != 0 ? kIncluded : 0));
  }
  // A requirement fails a valid row that it does not pass; it alone excludes the row
  // when no other requirement fails it.
  const std::size_t nq = res.passes.size();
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
    if (nq == 1) alone[q] += f;
  }
  if (nq > 1) {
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
    out[r].metric.resize(n);
    out[r].flags.resize(n);
    if (options.per_row_detail) {
      out[r].first_failing.resize(n);
      out[r].ids.resize(n);
    }
  }

  const unsigned hw = std::max(1U, std::thread::hardware_concurrency());
  const auto threads =
      static_cast<std::size_t>(options.threads > 0 ? static_cast<unsigned>(options.threads) : hw);
  std::vector<Worker> workers(threads);
  for (Worker& w : workers) {
    for (std::size_t r = 0; r < rule_sets.size(); ++r) {
      w.programs.emplace_back(*rule_sets[r]);
      w.fails.emplace_back(rule_sets[r]->requirements.size(), 0);
      w.alone.emplace_back(rule_sets[r]->requirements.size(), 0);
    }
  }

  // Batches are read `threads` at a time (decoded side by side), then cut into pieces
  // of rows that the workers take in turn. The next read runs while this one is
  // evaluated (two sets of views, used in turn): the cores that one phase leaves idle
  // at its end, the other fills.
  struct Group {
    std::size_t first = 0, count = 0;
    std::vector<BatchView> views;
    // Per batch: per rule set, per requirement, what the statistics decide (empty:
    // nothing); per column, whether it is left unread.
    std::vector<std::vector<std::vector<expr::Truth>>> decided;
    std::vector<std::vector<std::uint8_t>> skip;
    std::int64_t n_decided = 0;
  };
  const auto prepare = [&](Group& g, std::size_t first) {
    g.first = first;
    g.count = std::min(threads, n_batches - first);
    const std::size_t count = g.count;
    auto& decided = g.decided;
    auto& skip = g.skip;
    g.n_decided = 0;
    decided.assign(count, std::vector<std::vector<expr::Truth>>(rule_sets.size()));
    skip.assign(count, std::vector<std::uint8_t>(names.size(), 0));
    for (std::size_t k = 0; k < count && options.use_statistics; ++k) {
      const auto ranges = data.column_ranges(first + k, names);
      // A column can stay unread when its range is known (no NaN, no NULL: its input
      // check is vacuous), it is no metric nor the id, and every requirement reading
      // it is decided.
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
          g.n_decided += d[q] != expr::Truth::unknown;
          if (d[q] != expr::Truth::unknown) continue;
          for (std::size_t s = 0; s < slots[r].size(); ++s) {
            if (reads[r][q][s]) needed[slots[r][s]] = 1;
          }
        }
        if (any) decided[k][r] = std::move(d);
      }
      for (std::size_t c = 0; c < names.size(); ++c) skip[k][c] = needed[c] == 0;
    }
    data.read_views(first, count, names, g.views, &skip);
  };
  Group groups[2];
  if (n_batches > 0) prepare(groups[0], 0);
  for (std::size_t gi = 0; n_batches > 0; ++gi) {
    Group& group = groups[gi % 2];
    const std::size_t first = group.first, count = group.count;
    const std::vector<BatchView>& views = group.views;
    const auto& decided = group.decided;
    const auto& skip = group.skip;
    const bool last = first + count >= n_batches;
    std::future<void> read_ahead;
    if (!last)
      read_ahead =
          std::async(std::launch::async, prepare, std::ref(groups[(gi + 1) % 2]), first + count);
    scan.decided += group.n_decided;
    if (options.metric_bins && first == 0) {
      for (std::size_t r = 0; r < rule_sets.size(); ++r) {
        const BinScale scale =
            metric_scale(data, names[metric_col[r]], views, count, metric_col[r]);
        for (Worker& w : workers) w.bins.emplace_back(scale);
      }
    }
    scan.batches += static_cast<std::int64_t>(count);
    for (std::size_t k = 0; k < count; ++k) {
      for (std::size_t c = 0; c < names.size(); ++c)
        (skip[k][c] ? scan.chunks_skipped : scan.chunks_read)++;
    }
    struct Piece {
      std::size_t view, begin, end;
    };
    std::vector<Piece> pieces;
    for (std::size_t k = 0; k < count; ++k) {
      for (std::size_t a = 0; a < views[k].rows; a += kPieceRows) {
        pieces.push_back({k, a, std::min(views[k].rows, a + kPieceRows)});
      }
    }
    std::atomic<std::size_t> next{0};
    std::vector<std::exception_ptr> errors(threads);
    const auto work = [&](std::size_t t) {
      try {
        Worker& w = workers[t];
        expr::BatchInput in;
        for (std::size_t p = next++; p < pieces.size(); p = next++) {
          const Piece& piece = pieces[p];
          const BatchView& view = views[piece.view];
          const std::size_t base = batch_offset[first + piece.view];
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
              prog.run(in, w.result, decided[piece.view][r]);
              record(w.result, rows, view.values[metric_col[r]] + start, base + start, view, start,
                     id_column, static_cast<std::int64_t>(base), options.per_row_detail, out[r],
                     w.fails[r], w.alone[r], w.n_failed);
              if (options.metric_bins) {
                w.bins[r].add(out[r].metric.data() + base + start,
                              out[r].flags.data() + base + start, rows);
              }
            }
          }
        }
      } catch (...) {
        errors[t] = std::current_exception();
      }
    };
    const std::size_t busy = std::min(threads, pieces.size());
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < busy; ++t) pool.emplace_back(work, t);
    work(0);
    for (std::thread& th : pool) th.join();
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
    for (Worker& w : workers) {
      for (std::size_t r = 0; r < w.bins.size(); ++r) w.bins[r].flush_into(out[r].bins);
    }
    if (last) break;
    read_ahead.get();  // a read error surfaces here, after the batches before it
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
