#include "engine/modal/damped_modes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "engine/model/assembly.hpp"
#include "tests/support/setups.hpp"

namespace mountscreen {
namespace {

struct Problem {
  Model model;
  std::vector<MountSI> mounts;
  Mat6 K, C;
  RealModes real;
  explicit Problem(const mountscreen::Setup& s) : model(s), mounts(model.mounts()) { refresh(); }
  void refresh() {
    assemble_stiffness_damping(mounts, K, C);
    RealModeWorkspace ws;
    solve_real_modes(model.mass_matrix(), model.mass_cholesky_inverse(), K, ws, real);
  }
  DampedOutcome solve(DampedModes& out, bool fallback) const {
    DampedModeWorkspace ws;
    DampedModeOptions opt;
    opt.force_fallback = fallback;
    return solve_damped_modes(model.mass_matrix(), model.mass_inverse(), C, K, real, ws, out, opt);
  }
};

// Pairs sorted by damped frequency, for comparing two solutions.
std::vector<int> order_by_frequency(const DampedModes& d) {
  std::vector<int> idx = {0, 1, 2, 3, 4, 5};
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return d.lambda[a].imag() < d.lambda[b].imag(); });
  return idx;
}

// Modal reconstruction of the impulse state: 2 Re sum coef_i [x_i; lambda_i x_i] = [0; M^-1 e5].
void expect_reconstructs_initial_state(const Problem& p, const DampedModes& d) {
  CVec6 q = CVec6::Zero(), v = CVec6::Zero();
  for (int i = 0; i < 6; ++i) {
    q += d.unit_impulse_coef[i] * d.x.col(i);
    v += d.unit_impulse_coef[i] * d.lambda[i] * d.x.col(i);
  }
  const Vec6 want = p.model.mass_inverse().col(4);
  EXPECT_LE((2.0 * q.real()).norm(), 1e-10 * want.norm());
  EXPECT_LE((2.0 * v.real() - want).norm(), 1e-10 * want.norm());
}

TEST(DampedModes, FastPathSolvesTheQuadraticEigenproblem) {
  const Problem p(fixtures::nominal_setup());
  DampedModes d;
  ASSERT_EQ(p.solve(d, false), DampedOutcome::ok);
  EXPECT_FALSE(d.used_fallback);
  const Mat6& M = p.model.mass_matrix();
  for (int i = 0; i < 6; ++i) {
    const Complex l = d.lambda[i];
    EXPECT_GT(l.imag(), 0.0);
    EXPECT_LT(l.real(), 0.0);
    const CVec6 r = (l * l * M + l * p.C + p.K).cast<Complex>() * d.x.col(i);
    EXPECT_LE(r.norm(), 1e-10 * p.K.norm() * d.x.col(i).norm()) << i;
  }
  expect_reconstructs_initial_state(p, d);
}

TEST(DampedModes, FastPathAgreesWithFull12x12SolverOnRandomSetups) {
  Problem p(fixtures::nominal_setup());
  std::mt19937 rng(2022);
  std::uniform_real_distribution<double> f(0.5, 1.5);
  const std::vector<MountSI> nominal = p.mounts;
  int fast = 0;
  for (int trial = 0; trial < 200; ++trial) {
    for (std::size_t m = 0; m < nominal.size(); ++m) {
      for (int a = 0; a < 3; ++a) {
        p.mounts[m].k_n_per_m[a] = nominal[m].k_n_per_m[a] * f(rng);
        p.mounts[m].c_ns_per_m[a] = nominal[m].c_ns_per_m[a] * f(rng);
      }
    }
    p.refresh();
    DampedModes a, b;
    ASSERT_EQ(p.solve(a, false), DampedOutcome::ok);
    ASSERT_EQ(p.solve(b, true), DampedOutcome::ok);
    ASSERT_TRUE(b.used_fallback);
    fast += a.used_fallback ? 0 : 1;
    const auto ia = order_by_frequency(a), ib = order_by_frequency(b);
    for (int i = 0; i < 6; ++i) {
      const Complex la = a.lambda[ia[i]], lb = b.lambda[ib[i]];
      EXPECT_LE(std::abs(la - lb), 1e-9 * std::abs(lb)) << trial << " mode " << i;
      // The physically meaningful product coef * x does not depend on normalisation.
      const CVec6 xa = a.unit_impulse_coef[ia[i]] * a.x.col(ia[i]);
      const CVec6 xb = b.unit_impulse_coef[ib[i]] * b.x.col(ib[i]);
      EXPECT_LE((xa - xb).norm(), 1e-7 * xb.norm() + 1e-14) << trial << " mode " << i;
    }
    // The analytic condition number equals the one from an explicit LU inverse.
    EXPECT_NEAR(a.cond1, b.cond1, 1e-6 * b.cond1) << trial;
    expect_reconstructs_initial_state(p, a);
    expect_reconstructs_initial_state(p, b);
  }
  EXPECT_GT(fast, 190);  // the fast path is the common case for mount damping
}

TEST(DampedModes, ProportionalDampingHasClosedFormEigenvalues) {
  // C = alpha K: each undamped mode keeps its shape and
  // lambda = -zeta w + i w sqrt(1 - zeta^2), 2 zeta w = alpha w^2.
  Problem p(fixtures::nominal_setup());
  const double alpha = 2e-3;  // s
  for (auto& m : p.mounts) m.c_ns_per_m = alpha * m.k_n_per_m;
  p.refresh();
  DampedModes d;
  ASSERT_EQ(p.solve(d, false), DampedOutcome::ok);
  const auto idx = order_by_frequency(d);
  for (int i = 0; i < 6; ++i) {
    const double w = std::sqrt(p.real.omega2[i]);
    const double zeta = 0.5 * alpha * w;
    const Complex want(-zeta * w, w * std::sqrt(1.0 - zeta * zeta));
    EXPECT_LE(std::abs(d.lambda[idx[i]] - want), 1e-10 * w) << i;
  }
}

TEST(DampedModes, HeavyDampingIsOverdampedAndNegativeDampingUnstable) {
  Problem heavy(fixtures::nominal_setup());
  for (auto& m : heavy.mounts) m.c_ns_per_m *= 2000.0;
  heavy.refresh();
  DampedModes d;
  EXPECT_EQ(heavy.solve(d, false), DampedOutcome::overdamped);

  Problem negative(fixtures::nominal_setup());
  for (auto& m : negative.mounts) m.c_ns_per_m *= -1.0;
  negative.refresh();
  EXPECT_EQ(negative.solve(d, false), DampedOutcome::unstable);
  EXPECT_EQ(negative.solve(d, true), DampedOutcome::unstable);
}

TEST(DampedModes, ZeroDampingGivesTheUndampedModesOnBothPaths) {
  // C = 0: the eigenvalues are +-i w of K phi = w^2 M phi, an undamped (valid) setup.
  Problem p(fixtures::nominal_setup());
  for (auto& m : p.mounts) m.c_ns_per_m.setZero();
  p.refresh();
  for (const bool fallback : {false, true}) {
    DampedModes d;
    ASSERT_EQ(p.solve(d, fallback), DampedOutcome::ok) << fallback;
    const std::vector<int> idx = order_by_frequency(d);
    for (int i = 0; i < kDofs; ++i) {
      const double w = std::sqrt(p.real.omega2[i]);
      EXPECT_LE(std::abs(d.lambda[idx[i]] - Complex(0.0, w)), 1e-10 * w) << i << " " << fallback;
    }
    expect_reconstructs_initial_state(p, d);
  }
}

TEST(Mac, KnownValues) {
  const Vec6 a = (Vec6() << 1, 0, 0, 0, 0, 0).finished();
  const Vec6 b = (Vec6() << 0, 1, 0, 0, 0, 0).finished();
  EXPECT_DOUBLE_EQ(mac(a, a.cast<Complex>()), 1.0);
  EXPECT_DOUBLE_EQ(mac(a, b.cast<Complex>()), 0.0);
  // Invariant under complex scaling of the shape.
  const Vec6 c = (Vec6() << 1, 2, 3, 4, 5, 6).finished();
  const CVec6 cz = c.cast<Complex>() * Complex(0.3, -2.0);
  EXPECT_NEAR(mac(c, cz), 1.0, 1e-15);
  // |(1,1).(1,0)|^2 / (2 * 1) = 1/2
  const Vec6 d = (Vec6() << 1, 1, 0, 0, 0, 0).finished();
  EXPECT_NEAR(mac(d, a.cast<Complex>()), 0.5, 1e-15);
}

}  // namespace
}  // namespace mountscreen
