// The vectorised program against the scalar reference evaluator on random
// expressions and random data (NaNs and NULLs included): they must agree row by row.
// Built three times (tests/engine/CMakeLists.txt): with the kernel variant chosen at
// load time, and with the baseline and the AVX2 variant each on its own.
#include "engine/expr/program.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "engine/expr/reference.hpp"
#include "tests/support/random_expr.hpp"

namespace mountscreen::expr {
namespace {

using fixtures::RandomExpr;

// The AVX2 build of the kernel runs only on a CPU that has it.
#ifdef MS_TEST_AVX2_KERNEL
#define MS_SKIP_WITHOUT_KERNEL_ISA() \
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this CPU has no AVX2"
#else
#define MS_SKIP_WITHOUT_KERNEL_ISA() static_cast<void>(0)
#endif

TEST(Program, AgreesWithTheReferenceEvaluator) {
  MS_SKIP_WITHOUT_KERNEL_ISA();
  std::mt19937 rng(42);
  constexpr int kSlots = 4;
  constexpr std::size_t kRows = 1000;
  for (int trial = 0; trial < 200; ++trial) {
    RandomExpr gen(rng, kSlots);
    RuleSet rs;
    for (int s = 0; s < kSlots; ++s) {
      std::string name = "c";
      name += std::to_string(s);
      rs.columns.push_back(name);
    }
    rs.metric_slot = 0;
    const int nreq = std::uniform_int_distribution<int>(1, 3)(rng);
    for (int q = 0; q < nreq; ++q) {
      std::string label = "r";
      label += std::to_string(q);
      rs.requirements.push_back({label, gen.condition(3), {}});
    }

    std::vector<std::vector<double>> data(kSlots, std::vector<double>(kRows));
    std::vector<std::vector<std::uint8_t>> valid(kSlots, std::vector<std::uint8_t>(kRows, 1));
    std::uniform_real_distribution<double> u(-4, 4);
    std::uniform_int_distribution<int> rare(0, 99);
    for (int s = 0; s < kSlots; ++s) {
      for (std::size_t i = 0; i < kRows; ++i) {
        data[s][i] = rare(rng) == 0 ? std::nan("") : std::round(u(rng) * 4) / 4;  // ties for == and !=
        if (rare(rng) == 1) valid[s][i] = 0;
      }
    }
    // Batches of an odd size, to exercise partial batches.
    Program prog(rs, 97);
    BatchOutput out;
    for (std::size_t start = 0; start < kRows; start += 97) {
      const std::size_t n = std::min<std::size_t>(97, kRows - start);
      BatchInput in;
      in.rows = n;
      for (int s = 0; s < kSlots; ++s) {
        in.columns.push_back(data[s].data() + start);
        in.validity.push_back(valid[s].data() + start);
      }
      prog.run(in, out);
      for (std::size_t i = 0; i < n; ++i) {
        std::vector<double> row(kSlots);
        bool any_missing = false;
        for (int s = 0; s < kSlots; ++s) {
          row[s] = valid[s][start + i] ? data[s][start + i] : std::nan("");
          any_missing |= std::isnan(row[s]);
        }
        bool nan_cmp = false, all = true;
        for (std::size_t q = 0; q < rs.requirements.size(); ++q) {
          const auto& c = rs.requirements[q].condition;
          nan_cmp |= has_nan_comparison(c, row);
          const bool pass = evaluate(c, row) != 0.0;
          all &= pass;
          if (!any_missing) {
            ASSERT_EQ(out.passes[q][i] != 0, pass) << trial << " row " << start + i;
          }
        }
        const bool want_valid = !any_missing && !nan_cmp;
        ASSERT_EQ(out.valid[i] != 0, want_valid) << trial << " row " << start + i;
        ASSERT_EQ(out.included[i] != 0, want_valid && all) << trial << " row " << start + i;
      }
    }
  }
}

TEST(Reference, MarginSignsAndCombinators) {
  auto col = [](int s) {
    BoundExpr e;
    e.op = Op::column;
    e.slot = s;
    return e;
  };
  auto cmp = [&](Op op, int a, int b) {
    BoundExpr e;
    e.op = op;
    e.type = Type::boolean;
    e.args = {col(a), col(b)};
    return e;
  };
  const std::vector<double> row = {1.0, 4.0};
  EXPECT_EQ(margin(cmp(Op::le, 0, 1), row), 3.0);   // 1 <= 4 with 3 to spare
  EXPECT_EQ(margin(cmp(Op::ge, 0, 1), row), -3.0);  // 1 >= 4 fails by 3
  BoundExpr both;
  both.op = Op::and_;
  both.args = {cmp(Op::le, 0, 1), cmp(Op::ge, 0, 1)};
  EXPECT_EQ(margin(both, row), -3.0);
  both.op = Op::or_;
  EXPECT_EQ(margin(both, row), 3.0);
}

}  // namespace
}  // namespace mountscreen::expr

namespace mountscreen::expr {
namespace {

// The line requirement in both operand orders (c1 * G + c2 and c2 + G * c1), which
// the program fuses into one multiply-add pass, against the reference row by row,
// with infinities (inf * c1 + c2 stays inf; -inf <= ... holds) and NaNs.
TEST(Program, FusedMultiplyAddAgreesWithTheReference) {
  MS_SKIP_WITHOUT_KERNEL_ISA();
  const auto col = [](int slot) {
    BoundExpr e;
    e.op = Op::column;
    e.slot = slot;
    return e;
  };
  const auto num = [](double v) {
    BoundExpr e;
    e.op = Op::constant;
    e.value = v;
    return e;
  };
  const auto bin = [](Op op, BoundExpr a, BoundExpr b) {
    BoundExpr e;
    e.op = op;
    e.type = op == Op::le || op == Op::gt ? Type::boolean : Type::number;
    e.args = {std::move(a), std::move(b)};
    return e;
  };
  RuleSet rs;
  rs.columns = {"EA", "G"};
  rs.metric_slot = 0;
  rs.requirements.push_back({"a", bin(Op::le, col(0), bin(Op::add, bin(Op::mul, num(1250), col(1)), num(95.7))), {}});
  rs.requirements.push_back({"b", bin(Op::gt, bin(Op::add, num(-3.25), bin(Op::mul, col(1), num(0.1))), col(0)), {}});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  constexpr std::size_t kRows = 3000;
  std::vector<double> ea(kRows), g(kRows);
  const double specials[] = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                             std::nan(""), 0.0, -0.0};
  for (std::size_t i = 0; i < kRows; ++i) {
    ea[i] = i % 101 == 0 ? specials[i % 5] : u(rng) * 1000;
    g[i] = i % 103 == 0 ? specials[(i / 3) % 5] : u(rng);
  }
  Program prog(rs, kRows);
  BatchInput in;
  in.rows = kRows;
  in.columns = {ea.data(), g.data()};
  in.validity = {nullptr, nullptr};
  BatchOutput out;
  prog.run(in, out);
  for (std::size_t i = 0; i < kRows; ++i) {
    const std::vector<double> row = {ea[i], g[i]};
    const bool missing = std::isnan(ea[i]) || std::isnan(g[i]);
    bool all = true, nan_cmp = false;
    for (std::size_t q = 0; q < 2; ++q) {
      const bool pass = evaluate(rs.requirements[q].condition, row) != 0.0;
      nan_cmp |= has_nan_comparison(rs.requirements[q].condition, row);
      all &= pass;
      if (!missing) {
        ASSERT_EQ(out.passes[q][i] != 0, pass) << "row " << i << " requirement " << q;
      }
    }
    ASSERT_EQ(out.valid[i] != 0, !missing && !nan_cmp) << "row " << i;
    ASSERT_EQ(out.included[i] != 0, !missing && !nan_cmp && all) << "row " << i;
  }
}

}  // namespace
}  // namespace mountscreen::expr
