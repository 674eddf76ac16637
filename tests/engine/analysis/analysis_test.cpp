#include "engine/analysis/analysis.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "tests/support/setups.hpp"

namespace mountscreen {
namespace {

namespace q = quantity;

bool all_nan(const Analysis& a) {
  return std::all_of(a.values.begin(), a.values.end(), [](double v) { return std::isnan(v); });
}

TEST(Analysis, NominalIsOkAndSane) {
  const Analysis a = analyze(Model(fixtures::nominal_setup()));
  ASSERT_EQ(a.status, Status::ok);
  for (int m = 0; m < kDofs; ++m) {
    // Spec: rigid-body modes between 4.5 and 16 Hz; damped below undamped.
    EXPECT_GT(a.f_hz(m), 4.5);
    EXPECT_LT(a.f_hz(m), 16.5);
    EXPECT_LT(a.values[q::kFd + m], a.f_hz(m));
    EXPECT_GT(a.values[q::kZeta + m], 0.0);
    EXPECT_LT(a.values[q::kZeta + m], 1.0);
  }
  EXPECT_GT(a.values[q::kEaCgZ], 0.0);  // spec: EA above the CG
  EXPECT_GT(a.vdv(), 0.0);
}

TEST(Analysis, CouplingMatrixRowsAndColumnsSumToHundred) {
  const Analysis a = analyze(Model(fixtures::nominal_setup()));
  for (int i = 0; i < kDofs; ++i) {
    double row = 0.0, col = 0.0;
    for (int j = 0; j < kDofs; ++j) {
      row += a.coupling_pct(i, j);
      col += a.coupling_pct(j, i);
    }
    EXPECT_NEAR(row, 100.0, 1e-10);
    EXPECT_NEAR(col, 100.0, 1e-10);
    EXPECT_DOUBLE_EQ(a.values[q::kImpurity + i], 100.0 - a.coupling_pct(i, i));
  }
}

TEST(Analysis, NamingMaximisesTheSummedDominantCoupling) {
  // The naming is the assignment with the largest sum of couplings, so no swap of
  // two names can increase it.
  const Analysis a = analyze(Model(fixtures::nominal_setup()));
  double best = 0.0;
  for (int m = 0; m < kDofs; ++m) best += a.coupling_pct(m, m);
  for (int i = 0; i < kDofs; ++i) {
    for (int j = i + 1; j < kDofs; ++j) {
      const double swapped = best - a.coupling_pct(i, i) - a.coupling_pct(j, j) +
                             a.coupling_pct(i, j) + a.coupling_pct(j, i);
      EXPECT_LE(swapped, best + 1e-12);
    }
  }
}

TEST(Analysis, SymmetricMountsAreFullyDecoupled) {
  const Analysis a = analyze(Model(fixtures::symmetric_four_mounts(0.0)));
  ASSERT_EQ(a.status, Status::ok);
  for (int m = 0; m < kDofs; ++m) {
    for (int d = 0; d < kDofs; ++d) EXPECT_NEAR(a.coupling_pct(m, d), m == d ? 100.0 : 0.0, 1e-9);
  }
  EXPECT_NEAR(a.values[q::kEaCgZ], 0.0, 1e-12);
  EXPECT_NEAR(a.vdv(), 0.0, 1e-9);  // RY alone: no force along X
}

TEST(Analysis, NamedFrequenciesOfTheDecoupledLayoutAreClosedForm) {
  // With mounts at (+-a, +-b, 0): w^2 = 4 k / m for translations and e.g.
  // w_RY^2 = 4 kz a^2 / Iyy, w_RX^2 = 4 kz b^2 / Ixx, w_RZ^2 = 4 (kx b^2 + ky a^2) / Izz.
  const mountscreen::Setup s = fixtures::symmetric_four_mounts(0.0);
  const Analysis an = analyze(Model(s));
  const Vec3 k = s.mounts[0].stiffness_n_per_mm * 1e3;
  const double a = 0.3, b = 0.45, m = 275.0;
  const double w2[6] = {4 * k.x() / m, 4 * k.y() / m, 4 * k.z() / m, 4 * k.z() * b * b / 20.0,
                        4 * k.z() * a * a / 10.0, 4 * (k.x() * b * b + k.y() * a * a) / 17.0};
  for (int d = 0; d < 6; ++d) {
    EXPECT_NEAR(an.f_hz(d), std::sqrt(w2[d]) / (2 * M_PI), 1e-9) << kDofNames[d];
  }
}

TEST(Analysis, RaisedSymmetricMountsPutTheElasticAxisAtTheirHeight) {
  const Analysis a = analyze(Model(fixtures::symmetric_four_mounts(75.0)));
  ASSERT_EQ(a.status, Status::ok);
  EXPECT_NEAR(a.values[q::kEaCgZ], 75.0, 1e-9);
  EXPECT_GT(a.vdv(), 0.0);
}

TEST(Analysis, MountOrderDoesNotMatter) {
  mountscreen::Setup s = fixtures::nominal_setup();
  const Analysis a = analyze(Model(s));
  std::reverse(s.mounts.begin(), s.mounts.end());
  const Analysis b = analyze(Model(s));
  for (int i = 0; i < q::kCount; ++i) {
    EXPECT_NEAR(a.values[i], b.values[i], 1e-9 * std::max(1.0, std::abs(a.values[i])))
        << q::columns()[i].name;
  }
}

TEST(Analysis, FastAndFallbackDampedPathsGiveTheSameQuantities) {
  const Model model(fixtures::nominal_setup());
  auto ws = std::make_unique<AnalysisWorkspace>();
  Analysis fast, full;
  analyze(model, model.mounts(), *ws, fast);
  ws->damped_options.force_fallback = true;
  analyze(model, model.mounts(), *ws, full);
  ASSERT_FALSE(fast.used_fallback);
  ASSERT_TRUE(full.used_fallback);
  for (int i = 0; i < q::kCount; ++i) {
    EXPECT_NEAR(fast.values[i], full.values[i], 1e-8 * std::max(1.0, std::abs(full.values[i])))
        << q::columns()[i].name;
  }
}

TEST(Analysis, ReusingAWorkspaceGivesIdenticalResults) {
  const Model model(fixtures::nominal_setup());
  std::vector<MountSI> other = model.mounts();
  for (auto& m : other) m.k_n_per_m *= 1.3;
  auto ws = std::make_unique<AnalysisWorkspace>();
  Analysis a1, b, a2;
  analyze(model, model.mounts(), *ws, a1);
  analyze(model, other, *ws, b);
  analyze(model, model.mounts(), *ws, a2);
  EXPECT_EQ(a1.values, a2.values);  // bitwise
  EXPECT_NE(a1.values[q::kF], b.values[q::kF]);
  EXPECT_EQ(ws->analyses, 3);
}

TEST(Analysis, StatusKNotPd) {
  mountscreen::Setup s = fixtures::nominal_setup();
  s.mounts.resize(1);  // one mount point cannot hold three rotations
  const Analysis a = analyze(Model(s));
  EXPECT_EQ(a.status, Status::K_not_pd);
  EXPECT_TRUE(all_nan(a));
}

TEST(Analysis, StatusOverdamped) {
  mountscreen::Setup s = fixtures::nominal_setup();
  for (auto& m : s.mounts) m.damping_ns_per_mm *= 2000.0;
  const Analysis a = analyze(Model(s));
  EXPECT_EQ(a.status, Status::overdamped);
  EXPECT_TRUE(all_nan(a));
}

TEST(Analysis, StatusUnstable) {
  // Negative damping cannot come from a setup file; build it in code.
  const Model model(fixtures::nominal_setup());
  std::vector<MountSI> mounts = model.mounts();
  for (auto& m : mounts) m.c_ns_per_m *= -1.0;
  auto ws = std::make_unique<AnalysisWorkspace>();
  Analysis a;
  analyze(model, mounts, *ws, a);
  EXPECT_EQ(a.status, Status::unstable);
  EXPECT_TRUE(all_nan(a));
}

TEST(Analysis, UndampedSetupIsOkWithTheQuantitiesOfMAndK) {
  // Every damping 0: the setup is valid (docs/physics.md, Status). The quantities
  // of M and K alone are those of the damped setup, bit for bit (nothing of C
  // enters them); the damped modes are the undamped ones: fd = f, zeta = 0.
  mountscreen::Setup s = fixtures::nominal_setup();
  const Analysis damped = analyze(Model(s));
  for (auto& m : s.mounts) m.damping_ns_per_mm.setZero();
  for (const bool fallback : {false, true}) {
    const Model model(s);
    auto ws = std::make_unique<AnalysisWorkspace>();
    ws->damped_options.force_fallback = fallback;
    Analysis a;
    analyze(model, model.mounts(), *ws, a);
    ASSERT_EQ(a.status, Status::ok) << fallback;
    EXPECT_EQ(a.used_fallback, fallback);
    const double tol = fallback ? 1e-8 : 0.0;
    for (int d = 0; d < kDofs; ++d) {
      EXPECT_NEAR(a.values[q::kFd + d], a.values[q::kF + d], tol * a.values[q::kF + d]) << d;
      EXPECT_EQ(a.values[q::kZeta + d], 0.0) << d;
    }
    for (int i = 0; i < q::kCount; ++i) {
      if (i >= q::kFd && i < q::kImpurity) continue;  // fd, zeta depend on C
      if (i == q::kVdv) continue;
      EXPECT_EQ(a.values[i], damped.values[i]) << q::columns()[i].name;
    }
    EXPECT_TRUE(std::isfinite(a.vdv()));
    EXPECT_GT(a.vdv(), damped.vdv());  // nothing dissipates the impulse
  }
}

TEST(Analysis, StatusIllConditioned) {
  // A vertical stiffness 1e13 times the others: |lambda| spans ~6.5 decades, K is
  // still positive definite, and the unit-column eigenvector matrix of [q; q'] has
  // a condition number above 1e8 (it grows like the spread of |lambda|).
  mountscreen::Setup s = fixtures::symmetric_four_mounts(0.0);
  for (auto& m : s.mounts) m.stiffness_n_per_mm.z() *= 1e13;
  const Analysis a = analyze(Model(s));
  EXPECT_EQ(a.status, Status::ill_conditioned);
  EXPECT_GT(a.cond1, kIllConditionedLimit);
  EXPECT_TRUE(all_nan(a));
}

TEST(Analysis, StatusNames) {
  EXPECT_EQ(to_string(Status::ok), "ok");
  EXPECT_EQ(to_string(Status::K_not_pd), "K_not_pd");
  EXPECT_EQ(to_string(Status::overdamped), "overdamped");
  EXPECT_EQ(to_string(Status::unstable), "unstable");
  EXPECT_EQ(to_string(Status::ill_conditioned), "ill_conditioned");
}

TEST(Analysis, NominalGoldenValuesRegressionGuard) {
  // Not a proof of correctness (the tests above are): a tripwire against unintended
  // changes. Values recorded from this implementation.
  const Analysis a = analyze(Model(fixtures::nominal_setup()));
  EXPECT_NEAR(a.coupling_pct(0, 0), 66.95, 0.01);
  EXPECT_NEAR(a.coupling_pct(1, 1), 92.04, 0.01);
  EXPECT_NEAR(a.coupling_pct(2, 2), 64.78, 0.01);
  EXPECT_NEAR(a.coupling_pct(3, 3), 94.01, 0.01);
  EXPECT_NEAR(a.coupling_pct(4, 4), 75.77, 0.01);
  EXPECT_NEAR(a.coupling_pct(5, 5), 85.49, 0.01);
  EXPECT_NEAR(a.values[q::kEaCgZ], 54.24, 0.01);
  EXPECT_NEAR(a.vdv(), 325.29, 0.01);
}

}  // namespace
}  // namespace mountscreen
