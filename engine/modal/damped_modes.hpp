// Damped (complex) modes of  M q'' + C q' + K q = 0.
//
// State form z = [q; q'], z' = A z, A = [[0, I], [-M^-1 K, -M^-1 C]] (12x12); the
// eigenvalues come in conjugate pairs and only the member with Im(lambda) > 0 is
// stored. Each pair is (lambda, x) with (lambda^2 M + lambda C + K) x = 0 and
// state eigenvector psi = [x; lambda x].
//
// Fast path: each pair is found from an undamped mode (w_i, phi_i) by Rayleigh-
// quotient iteration on the quadratic eigenproblem (a 6x6 complex solve per step),
// which converges in 2-4 steps for the damping of engine mounts. The symmetric
// linearisation  [[C, M], [M, 0]] z' + [[K, 0], [0, -M]] z = 0  makes psi its own
// left eigenvector (plain transpose), so after normalising
//     x^T (C + 2 lambda M) x = 1
// the modal coordinate of any state is psi^T [[C, M], [M, 0]] z, with no inverse.
// Fallback: the full 12x12 eigen-decomposition (Eigen::EigenSolver) with modal
// coordinates from an LU solve, whenever an iteration does not converge to a
// small backward error or two pairs coincide (close modes, heavy damping).
#pragma once

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <array>

#include "engine/modal/real_modes.hpp"
#include "engine/model/types.hpp"

namespace mountscreen {

enum class DampedOutcome {
  ok,
  overdamped,  // an eigenvalue with |Im lambda| <= 1e-10 |lambda|
  unstable,    // an eigenvalue with Re lambda > kUndampedTolerance |lambda|
};

// |Re lambda| <= kUndampedTolerance |lambda| is an undamped mode (zeta = 0, fd = f):
// valid, as every setup whose damping is all 0. docs/physics.md, Status.
inline constexpr double kUndampedTolerance = 1e-12;

struct DampedModes {
  std::array<Complex, kDofs> lambda;  // Im > 0; rad/s
  CMat6 x;                            // column i: displacement part of pair i
  // Modal coordinate of pair i for the state z0 = [0; M^-1 e_RY] left by a unit
  // impulse of torque about Y (1 N*m*s): z(t) = 2 Re sum_i coef_i psi_i e^{lambda_i t}.
  std::array<Complex, kDofs> unit_impulse_coef;
  // 1-norm condition number of the 12x12 eigenvector matrix with unit 2-norm columns.
  double cond1 = 0.0;
  bool used_fallback = false;
};

struct DampedModeWorkspace {
  Eigen::EigenSolver<Mat12> eigen12;
  Eigen::PartialPivLU<CMat12> lu12;
  Mat12 state;
};

struct DampedModeOptions {
  int max_iterations = 12;
  double backward_error_tol = 1e-12;  // accept a fast-path pair below this
  bool force_fallback = false;        // for tests and benchmarks
};

// `real` must hold the undamped modes of (M, K); `mass_inverse` = M^-1.
DampedOutcome solve_damped_modes(const Mat6& M, const Mat6& mass_inverse, const Mat6& C,
                                 const Mat6& K, const RealModes& real, DampedModeWorkspace& ws,
                                 DampedModes& out, const DampedModeOptions& options = {});

// Plain, unweighted modal assurance criterion between a real shape and the
// displacement part of a complex one: |phi^T x|^2 / ((phi^T phi)(x^H x)).
double mac(const Eigen::Ref<const Vec6>& phi, const Eigen::Ref<const CVec6>& x);

}  // namespace mountscreen
