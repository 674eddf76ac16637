#include "engine/response/vdv_exact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/analysis/analysis.hpp"
#include "engine/response/time_stepping.hpp"
#include "tests/support/setups.hpp"

namespace mountscreen {
namespace {

// integral_0^T e^{-a t} cos(b t + c) dt, closed form.
double damped_cos_integral(double a, double b, double c, double T) {
  const std::complex<double> s(-a, b);
  return (std::exp(std::complex<double>(0.0, c)) * (std::exp(s * T) - 1.0) / s).real();
}

// VDV of a single damped rotational oscillator I th'' + c th' + k th = 0,
// th(0) = 0, th'(0) = H/I, whose force on the chassis is F = kxz th + cxz th'.
// F = R e^{-s t} sin(wd t + phi) and sin^4 = 3/8 - cos(2.)/2 + cos(4.)/8.
double one_dof_vdv(double inertia, double k, double c, double kxz, double cxz, double H, double T) {
  const double sigma = c / (2.0 * inertia);
  const double wd = std::sqrt(k / inertia - sigma * sigma);
  const double amp = H / (inertia * wd);
  const double A = amp * (kxz - cxz * sigma);
  const double B = amp * cxz * wd;
  const double R = std::hypot(A, B);
  const double phi = std::atan2(B, A);
  const double a = 4.0 * sigma;
  const double integral = std::pow(R, 4) * (3.0 / 8.0 * (1.0 - std::exp(-a * T)) / a -
                                            0.5 * damped_cos_integral(a, 2.0 * wd, 2.0 * phi, T) +
                                            0.125 * damped_cos_integral(a, 4.0 * wd, 4.0 * phi, T));
  return std::pow(integral, 0.25);
}

TEST(VdvExact, OneDofLimitMatchesClosedForm) {
  // Four symmetric mounts at height h under a body of enormous mass: translations
  // freeze and only RY moves, so the transmitted force is that of a 1-DOF
  // oscillator. The error of the limit is O(k/(m w^2)) ~ 1e-9 here.
  const double h_mm = 120.0, a_mm = 300.0;
  mountscreen::Setup s = fixtures::symmetric_four_mounts(h_mm, 1e12, a_mm);
  const Model model(s);
  const Analysis an = analyze(model);
  ASSERT_EQ(an.status, Status::ok);
  const MountSpec& m = s.mounts[0];
  const double h = h_mm * 1e-3, a = a_mm * 1e-3;
  const double kx = m.stiffness_n_per_mm.x() * 1e3, kz = m.stiffness_n_per_mm.z() * 1e3;
  const double cx = m.damping_ns_per_mm.x() * 1e3, cz = m.damping_ns_per_mm.z() * 1e3;
  const double want = one_dof_vdv(10.0, 4.0 * (kx * h * h + kz * a * a), 4.0 * (cx * h * h + cz * a * a),
                                  4.0 * kx * h, 4.0 * cx * h, 10.0, 2.0);
  EXPECT_NEAR(an.vdv(), want, 1e-6 * want);
}

TEST(VdvExact, UndampedModeIntegratesItsZeroExponentTermsToTheWindowLength) {
  // One undamped mode: F = 2 Re(a e^{i w t}) = 2 cos(w t) for a = 1, and
  // integral 16 cos^4 = 16 (3T/8 + sin(2wT)/(4w) + sin(4wT)/(32w)): the s = 0 terms
  // (|a|^4 of S22) give the 3T/8 part, the others oscillate.
  ForceModes f;
  for (int i = 0; i < kDofs; ++i) {
    f.lambda[i] = Complex(0.0, 2.0 * M_PI * (3.0 + i));
    f.amplitude[i] = 0.0;
  }
  f.amplitude[0] = 1.0;
  const double w = f.lambda[0].imag();
  for (const double T : {2.0, 0.37, 10.0}) {
    const double want = 16.0 * (3.0 * T / 8.0 + std::sin(2 * w * T) / (4 * w) + std::sin(4 * w * T) / (32 * w));
    EXPECT_NEAR(force_fourth_power_integral(f, 0.0, T), want, 1e-12 * want) << T;
  }
  // Shifted window [t0, t1]: the antiderivative's difference.
  auto prim = [&](double t) {
    return 16.0 * (3.0 * t / 8.0 + std::sin(2 * w * t) / (4 * w) + std::sin(4 * w * t) / (32 * w));
  };
  EXPECT_NEAR(force_fourth_power_integral(f, 0.3, 1.9), prim(1.9) - prim(0.3), 1e-12 * prim(1.9));
}

TEST(VdvExact, UndampedSetupAgreesWithTimeStepping) {
  // Every damping 0: the exact sum (zero-exponent terms included) and the second
  // algorithm agree; the VDV over the finite window is finite.
  mountscreen::Setup s = fixtures::nominal_setup();
  for (auto& m : s.mounts) m.damping_ns_per_mm.setZero();
  const Model model(s);
  auto ws = std::make_unique<AnalysisWorkspace>();
  Analysis an;
  analyze(model, model.mounts(), *ws, an);
  ASSERT_EQ(an.status, Status::ok);
  ASSERT_TRUE(std::isfinite(an.vdv()));
  const double stepped = vdv_time_stepping(model.mass_inverse(), ws->K, ws->C, 10.0, 0.0, 2.0, 1e-4).vdv;
  EXPECT_NEAR(an.vdv(), stepped, 1e-4 * stepped);
}

TEST(VdvExact, MultisetSumEqualsQuadratureOfTheModalForce) {
  // Random modal forms, including nearly undamped pairs whose quadruple sums fall
  // into the small-|s T| series: compare with composite 8-point Gauss-Legendre.
  static const double x8[] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                              -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                              0.7966664774136267,  0.9602898564975363};
  static const double w8[] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                              0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                              0.2223810344533745, 0.1012285362903763};
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    ForceModes f;
    for (int i = 0; i < 6; ++i) {
      const double w = 2.0 * M_PI * (2.0 + 10.0 * u(rng));
      const double zeta = trial % 4 == 0 && i < 2 ? 1e-7 : 0.01 + 0.2 * u(rng);
      f.lambda[i] = Complex(-zeta * w, w * std::sqrt(1 - zeta * zeta));
      f.amplitude[i] = Complex(200.0 * (u(rng) - 0.5), 200.0 * (u(rng) - 0.5));
    }
    const double t0 = trial % 2 ? 0.0 : 0.3, t1 = 1.7;
    const int panels = 8000;
    const double h = (t1 - t0) / panels;
    double quad = 0.0;
    for (int p = 0; p < panels; ++p) {
      const double mid = t0 + (p + 0.5) * h;
      for (int g = 0; g < 8; ++g) quad += w8[g] * std::pow(force_at(f, mid + 0.5 * h * x8[g]), 4);
    }
    quad *= 0.5 * h;
    EXPECT_NEAR(force_fourth_power_integral(f, t0, t1), quad, 1e-9 * quad) << trial;
  }
}

struct Nominal {
  Model model{fixtures::nominal_setup()};
  std::unique_ptr<AnalysisWorkspace> ws = std::make_unique<AnalysisWorkspace>();
  Analysis an;
  Nominal() { analyze(model, model.mounts(), *ws, an); }
  TimeSteppingResult stepped(double dt, double t0 = 0.0, double t1 = 2.0) const {
    return vdv_time_stepping(model.mass_inverse(), ws->K, ws->C, 10.0, t0, t1, dt);
  }
};

TEST(VdvExact, AgreesWithTimeSteppingAtOneTenthMillisecond) {
  const Nominal n;
  ASSERT_EQ(n.an.status, Status::ok);
  const double stepped = n.stepped(1e-4).vdv;
  EXPECT_NEAR(n.an.vdv(), stepped, 1e-4 * n.an.vdv());
}

TEST(VdvExact, TimeSteppingConvergesAtSecondOrder) {
  const Nominal n;
  const double exact4 = std::pow(n.an.vdv(), 4);
  const double e1 = std::abs(n.stepped(4e-4).fourth_power_integral - exact4);
  const double e2 = std::abs(n.stepped(2e-4).fourth_power_integral - exact4);
  const double e3 = std::abs(n.stepped(1e-4).fourth_power_integral - exact4);
  EXPECT_NEAR(e1 / e2, 4.0, 0.4);
  EXPECT_NEAR(e2 / e3, 4.0, 0.4);
}

TEST(VdvExact, ShiftedWindowAgreesWithTimeStepping) {
  mountscreen::Setup s = fixtures::nominal_setup();
  s.excitation.window_start_s = 0.05;
  s.excitation.window_end_s = 0.6;
  const Model model(s);
  auto ws = std::make_unique<AnalysisWorkspace>();
  Analysis an;
  analyze(model, model.mounts(), *ws, an);
  const double stepped =
      vdv_time_stepping(model.mass_inverse(), ws->K, ws->C, 10.0, 0.05, 0.6, 2e-5).vdv;
  EXPECT_NEAR(an.vdv(), stepped, 1e-5 * an.vdv());
}

TEST(VdvExact, RandomSetupsAgreeWithTimeStepping) {
  const Model model(fixtures::nominal_setup());
  std::vector<MountSI> mounts = model.mounts();
  auto ws = std::make_unique<AnalysisWorkspace>();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> f(0.5, 1.5);
  for (int trial = 0; trial < 10; ++trial) {
    for (std::size_t m = 0; m < mounts.size(); ++m) {
      for (int a = 0; a < 3; ++a) {
        mounts[m].k_n_per_m[a] = model.mounts()[m].k_n_per_m[a] * f(rng);
        mounts[m].c_ns_per_m[a] = model.mounts()[m].c_ns_per_m[a] * f(rng);
      }
    }
    Analysis an;
    analyze(model, mounts, *ws, an);
    ASSERT_EQ(an.status, Status::ok);
    const double stepped = vdv_time_stepping(model.mass_inverse(), ws->K, ws->C, 10.0, 0.0, 2.0, 1e-4).vdv;
    EXPECT_NEAR(an.vdv(), stepped, 1e-4 * an.vdv()) << trial;
  }
}

TEST(VdvExact, LinearInTheImpulse) {
  mountscreen::Setup s = fixtures::nominal_setup();
  const double v10 = analyze(Model(s)).vdv();
  s.excitation.impulse_torque_y_nms = 25.0;
  const double v25 = analyze(Model(s)).vdv();
  s.excitation.impulse_torque_y_nms = -10.0;
  const double vm10 = analyze(Model(s)).vdv();
  EXPECT_NEAR(v25 / v10, 2.5, 1e-12);
  EXPECT_NEAR(vm10, v10, 1e-12 * v10);
}

}  // namespace
}  // namespace mountscreen
