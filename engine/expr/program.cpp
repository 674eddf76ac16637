#include "engine/expr/program.hpp"
#include "engine/expr/vector_clones.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/expr/scalar_ops.hpp"

// The block kernel is compiled for the baseline ISA and for AVX2 (vector_clones.hpp).
namespace mountscreen::expr {

namespace {

// An operand resolved for one block: a pointer to kBlock values, or a constant.
struct Src {
  const double* p = nullptr;
  double v = 0.0;
};

inline std::uint64_t mask(bool b) { return std::uint64_t{0} - static_cast<std::uint64_t>(b); }

template <class F>
inline void unary(double* d, Src a, std::size_t m, F f) {
  if (a.p != nullptr) {
    const double* x = a.p;
    for (std::size_t i = 0; i < m; ++i) d[i] = f(x[i]);
  } else {
    const double r = f(a.v);
    for (std::size_t i = 0; i < m; ++i) d[i] = r;
  }
}

template <class F>
inline void binary(double* d, Src a, Src b, std::size_t m, F f) {
  if (a.p != nullptr && b.p != nullptr) {
    const double* x = a.p;
    const double* y = b.p;
    for (std::size_t i = 0; i < m; ++i) d[i] = f(x[i], y[i]);
  } else if (a.p != nullptr) {
    const double* x = a.p;
    const double y = b.v;
    for (std::size_t i = 0; i < m; ++i) d[i] = f(x[i], y);
  } else if (b.p != nullptr) {
    const double x = a.v;
    const double* y = b.p;
    for (std::size_t i = 0; i < m; ++i) d[i] = f(x, y[i]);
  } else {
    const double r = f(a.v, b.v);
    for (std::size_t i = 0; i < m; ++i) d[i] = r;
  }
}

// A comparison and its NaN check in one pass: both write 64-bit lanes, so the loop
// stays vectorised.
template <class F>
inline void compare(double* d, std::uint64_t* bad, Src a, Src b, std::size_t m, F f) {
  const auto body = [&](double x, double y, std::size_t i) {
    d[i] = f(x, y) ? 1.0 : 0.0;
    bad[i] |= mask(x != x || y != y);
  };
  if (a.p != nullptr && b.p != nullptr) {
    const double* x = a.p;
    const double* y = b.p;
    for (std::size_t i = 0; i < m; ++i) body(x[i], y[i], i);
  } else if (a.p != nullptr) {
    const double* x = a.p;
    const double y = b.v;
    for (std::size_t i = 0; i < m; ++i) body(x[i], y, i);
  } else if (b.p != nullptr) {
    const double x = a.v;
    const double* y = b.p;
    for (std::size_t i = 0; i < m; ++i) body(x, y[i], i);
  } else {
    for (std::size_t i = 0; i < m; ++i) body(a.v, b.v, i);
  }
}

// d = p * k + z for a column or register p and a constant k; z a constant or a
// pointer. Two roundings, as in the unfused instructions (no FMA is enabled).
inline void mul_add(double* d, const double* p, double k, Src z, std::size_t m) {
  if (z.p != nullptr) {
    const double* w = z.p;
    for (std::size_t i = 0; i < m; ++i) {
      const double t = p[i] * k;
      d[i] = t + w[i];
    }
  } else {
    const double w = z.v;
    for (std::size_t i = 0; i < m; ++i) {
      const double t = p[i] * k;
      d[i] = t + w;
    }
  }
}

// bad[i] (|)= "one of the four columns is NaN"; fewer columns repeat a pointer.
template <bool First>
inline void nan_inputs(std::uint64_t* bad, const double* c0, const double* c1, const double* c2,
                       const double* c3, std::size_t m) {
  for (std::size_t i = 0; i < m; ++i) {
    const double a = c0[i], b = c1[i], c = c2[i], e = c3[i];
    const std::uint64_t nan = mask((a != a) | (b != b) | (c != c) | (e != e));
    if constexpr (First) {
      bad[i] = nan;
    } else {
      bad[i] |= nan;
    }
  }
}

struct BlockIo {
  std::size_t m = 0;             // rows in this block
  const double* const* columns;  // per slot, already offset to the block (may be null)
  const std::uint8_t* const* validity;
  std::size_t n_slots;
  const double* const* checked;  // the non-null columns
  std::size_t n_checked;
  const std::pair<std::size_t, std::size_t>* ranges;  // per requirement, of `code`
  const Truth* decided;                               // per requirement, or null
  double* regs;
  std::uint64_t* bad;
  std::uint64_t* ok;
  std::uint8_t* valid;  // outputs, offset to the block
  std::uint8_t* included;
  std::uint8_t* const* passes;
};

inline Src resolve(const Program::Operand& o, const BlockIo& io) {
  switch (o.kind) {
    case Program::Operand::Kind::column:
      return {io.columns[static_cast<std::size_t>(o.index)], 0.0};
    case Program::Operand::Kind::reg:
      return {io.regs + static_cast<std::size_t>(o.index) * Program::kBlock, 0.0};
    case Program::Operand::Kind::constant:
      break;
  }
  return {nullptr, o.value};
}

MS_VECTOR_CLONES
void run_block(const std::vector<Program::Instr>& code,
               const std::vector<Program::Operand>& results, const BlockIo& io) {
  const std::size_t m = io.m;
  std::uint64_t* bad = io.bad;
  // Referenced inputs that are NaN or NULL make a row invalid.
  if (io.n_checked == 0) {
    for (std::size_t i = 0; i < m; ++i) bad[i] = 0;
  }
  for (std::size_t s = 0; s < io.n_checked; s += 4) {
    const std::size_t last = io.n_checked - 1;
    const double* c0 = io.checked[s];
    const double* c1 = io.checked[std::min(s + 1, last)];
    const double* c2 = io.checked[std::min(s + 2, last)];
    const double* c3 = io.checked[std::min(s + 3, last)];
    if (s == 0) {
      nan_inputs<true>(bad, c0, c1, c2, c3, m);
    } else {
      nan_inputs<false>(bad, c0, c1, c2, c3, m);
    }
  }
  for (std::size_t s = 0; s < io.n_slots; ++s) {
    const std::uint8_t* v = io.validity[s];
    if (v == nullptr) continue;
    for (std::size_t i = 0; i < m; ++i) bad[i] |= mask(v[i] == 0);
  }

  for (std::size_t q = 0; q < results.size(); ++q) {
    if (io.decided != nullptr && io.decided[q] != Truth::unknown) continue;
    for (std::size_t c = io.ranges[q].first; c < io.ranges[q].second; ++c) {
      const Program::Instr& ins = code[c];
      double* d = io.regs + static_cast<std::size_t>(ins.dst) * Program::kBlock;
      const Src a = resolve(ins.a, io);
      const Src b = resolve(ins.b, io);
      if (ins.mul_add) {
        // One factor is a constant (fuse_mul_add checks it); x * k == k * x exactly.
        const Src z = resolve(ins.c, io);
        if (a.p != nullptr) {
          mul_add(d, a.p, b.v, z, m);
        } else {
          mul_add(d, b.p, a.v, z, m);
        }
        continue;
      }
      switch (ins.op) {
#define MS_UNARY(OP, EXPR)                           \
  case Op::OP:                                       \
    unary(d, a, m, [](double x) { return (EXPR); }); \
    break;
#define MS_BINARY(OP, EXPR)                                        \
  case Op::OP:                                                     \
    binary(d, a, b, m, [](double x, double y) { return (EXPR); }); \
    break;
#define MS_COMPARE(OP, EXPR)                                                     \
  case Op::OP:                                                                   \
    if (ins.check_nan) {                                                         \
      compare(d, bad, a, b, m, [](double x, double y) { return (EXPR); });       \
    } else {                                                                     \
      binary(d, a, b, m, [](double x, double y) { return (EXPR) ? 1.0 : 0.0; }); \
    }                                                                            \
    break;
        MS_UNARY(neg, -x)
        MS_UNARY(abs, std::fabs(x))
        MS_UNARY(sqrt, std::sqrt(x))
        MS_UNARY(exp, std::exp(x))
        MS_UNARY(log, std::log(x))
        MS_UNARY(not_, x != 0.0 ? 0.0 : 1.0)
        MS_BINARY(add, x + y)
        MS_BINARY(sub, x - y)
        MS_BINARY(mul, x * y)
        MS_BINARY(div, x / y)
        MS_BINARY(pow, std::pow(x, y))
        MS_BINARY(min, std::fmin(x, y))
        MS_BINARY(max, std::fmax(x, y))
        MS_BINARY(hypot, std::hypot(x, y))
        MS_COMPARE(lt, x < y)
        MS_COMPARE(le, x <= y)
        MS_COMPARE(gt, x > y)
        MS_COMPARE(ge, x >= y)
        MS_COMPARE(eq, x == y)
        MS_COMPARE(ne, x != y)
        MS_BINARY(and_, (x != 0.0 && y != 0.0) ? 1.0 : 0.0)
        MS_BINARY(or_, (x != 0.0 || y != 0.0) ? 1.0 : 0.0)
#undef MS_UNARY
#undef MS_BINARY
#undef MS_COMPARE
        case Op::constant:
        case Op::column:
          break;
      }
    }
  }

  // Byte stores may alias anything, so the output pointers are held in locals.
  std::uint64_t* ok = io.ok;
  std::uint8_t* valid = io.valid;
  std::uint8_t* included = io.included;
  if (results.size() == 1 && (io.decided == nullptr || io.decided[0] == Truth::unknown)) {
    // One requirement (the common case): every output in one pass.
    const Src res = resolve(results[0], io);
    std::uint8_t* p = io.passes[0];
    for (std::size_t i = 0; i < m; ++i) {
      const bool holds = (res.p != nullptr ? res.p[i] : res.v) != 0.0;
      const bool v = bad[i] == 0;
      valid[i] = static_cast<std::uint8_t>(v);
      p[i] = static_cast<std::uint8_t>(holds);
      included[i] = static_cast<std::uint8_t>(v & holds);
    }
    return;
  }
  for (std::size_t i = 0; i < m; ++i) {
    ok[i] = ~bad[i];
    valid[i] = static_cast<std::uint8_t>(bad[i] == 0);
  }
  for (std::size_t r = 0; r < results.size(); ++r) {
    Src res = resolve(results[r], io);
    if (io.decided != nullptr && io.decided[r] != Truth::unknown) {
      res = {nullptr, io.decided[r] == Truth::always ? 1.0 : 0.0};
    }
    std::uint8_t* p = io.passes[r];
    if (res.p != nullptr) {
      const double* x = res.p;
      for (std::size_t i = 0; i < m; ++i) {
        const bool holds = x[i] != 0.0;
        p[i] = static_cast<std::uint8_t>(holds);
        ok[i] &= mask(holds);
      }
    } else {
      const bool holds = res.v != 0.0;
      for (std::size_t i = 0; i < m; ++i) {
        p[i] = static_cast<std::uint8_t>(holds);
        ok[i] &= mask(holds);
      }
    }
  }
  for (std::size_t i = 0; i < m; ++i) included[i] = static_cast<std::uint8_t>(ok[i] & 1U);
}

}  // namespace

Program::Program(const RuleSet& rules, std::size_t max_batch)
    : max_batch_(max_batch), n_slots_(rules.columns.size()) {
  for (const auto& r : rules.requirements) {
    const std::size_t begin = code_.size();
    results_.push_back(emit(r.condition));
    fuse_mul_add(begin);
    code_of_.emplace_back(begin, code_.size());
  }
  regs_.assign(static_cast<std::size_t>(n_regs_) * kBlock, 0.0);
  bad_.assign(kBlock, 0);
  ok_.assign(kBlock, 0);
}

int Program::new_register() { return n_regs_++; }

// Pairs "t = a * b" (one factor a constant, the other not) and "d = t + c" or
// "d = c + t" that follow each other in a requirement's code become one fused
// instruction. Registers are written once and read once (the code is a tree), so t
// has no other reader.
void Program::fuse_mul_add(std::size_t begin) {
  using K = Operand::Kind;
  std::vector<Instr> out(code_.begin(), code_.begin() + static_cast<std::ptrdiff_t>(begin));
  for (std::size_t i = begin; i < code_.size(); ++i) {
    const Instr& mul = code_[i];
    const bool one_constant =
        mul.op == Op::mul && ((mul.a.kind == K::constant) != (mul.b.kind == K::constant));
    if (one_constant && i + 1 < code_.size() && code_[i + 1].op == Op::add) {
      const Instr& add = code_[i + 1];
      const auto is_t = [&](const Operand& o) { return o.kind == K::reg && o.index == mul.dst; };
      if (is_t(add.a) || is_t(add.b)) {
        Instr f = mul;
        f.dst = add.dst;
        f.mul_add = true;
        f.c = is_t(add.a) ? add.b : add.a;  // x + y == y + x exactly
        out.push_back(f);
        ++i;
        continue;
      }
    }
    out.push_back(mul);
  }
  code_ = std::move(out);
}

Program::Operand Program::emit(const BoundExpr& e) {
  if (e.op == Op::column) return {Operand::Kind::column, e.slot, 0.0};
  if (e.op == Op::constant) return {Operand::Kind::constant, 0, e.value};
  if (is_unary(e.op)) {
    const Operand a = emit(e.args.at(0));
    const int dst = new_register();
    code_.push_back({e.op, dst, a, a, false, false, {}});
    return {Operand::Kind::reg, dst, 0.0};
  }
  // n-ary nodes (only from hand-built trees) are left folds of binary ones.
  Operand acc = emit(e.args.at(0));
  for (std::size_t i = 1; i < e.args.size(); ++i) {
    const Operand b = emit(e.args[i]);
    const int dst = new_register();
    code_.push_back({e.op, dst, acc, b, is_comparison(e.op), false, {}});
    acc = {Operand::Kind::reg, dst, 0.0};
  }
  return acc;
}

void Program::run(const BatchInput& in, BatchOutput& out, std::span<const Truth> decided) {
  const std::size_t n = in.rows;
  if (n > max_batch_) throw std::logic_error("Program::run: batch larger than max_batch");
  if (!decided.empty() && decided.size() != results_.size()) {
    throw std::logic_error("Program::run: one decision per requirement");
  }
  out.valid.resize(n);
  out.included.resize(n);
  out.passes.resize(results_.size());
  for (auto& p : out.passes) p.resize(n);

  columns_.resize(n_slots_);
  validity_.resize(n_slots_);
  passes_.resize(results_.size());
  for (std::size_t start = 0; start < n; start += kBlock) {
    BlockIo io;
    io.m = std::min(kBlock, n - start);
    checked_.clear();
    for (std::size_t s = 0; s < n_slots_; ++s) {
      columns_[s] = in.columns[s] != nullptr ? in.columns[s] + start : nullptr;
      if (columns_[s] != nullptr) checked_.push_back(columns_[s]);
      validity_[s] = in.validity[s] != nullptr ? in.validity[s] + start : nullptr;
    }
    for (std::size_t r = 0; r < results_.size(); ++r) passes_[r] = out.passes[r].data() + start;
    io.columns = columns_.data();
    io.validity = validity_.data();
    io.n_slots = n_slots_;
    io.checked = checked_.data();
    io.n_checked = checked_.size();
    io.ranges = code_of_.data();
    io.decided = decided.empty() ? nullptr : decided.data();
    io.regs = regs_.data();
    io.bad = bad_.data();
    io.ok = ok_.data();
    io.valid = out.valid.data() + start;
    io.included = out.included.data() + start;
    io.passes = passes_.data();
    run_block(code_, results_, io);
  }
}

}  // namespace mountscreen::expr
