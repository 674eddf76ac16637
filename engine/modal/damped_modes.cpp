#include "engine/modal/damped_modes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace mountscreen {

namespace {

// |z| without std::abs's overflow-safe hypot, which is slow and not needed at the
// magnitudes of these systems; it differs from std::abs by at most an ulp or so.
inline double cabs(Complex z) { return std::sqrt(z.real() * z.real() + z.imag() * z.imag()); }

Complex closest_root(Complex qa, Complex qb, Complex qc, Complex target) {
  const Complex d = std::sqrt(qb * qb - 4.0 * qa * qc);
  const Complex r1 = (-qb + d) / (2.0 * qa);
  const Complex r2 = (-qb - d) / (2.0 * qa);
  return cabs(r1 - target) <= cabs(r2 - target) ? r1 : r2;
}

double norm1(const Mat6& m) { return m.cwiseAbs().colwise().sum().maxCoeff(); }

// Q(lambda) = lambda^2 M + lambda C + K, split into real and imaginary parts and
// kept with the right-hand side for an in-place solve.
struct QuadraticSystem {
  double re[kDofs][kDofs];
  double im[kDofs][kDofs];
  double bre[kDofs];
  double bim[kDofs];

  void form(const Mat6& M, const Mat6& C, const Mat6& K, Complex lambda) {
    const double lr = lambda.real();
    const double li = lambda.imag();
    const double l2r = lr * lr - li * li;
    const double l2i = lr * li + li * lr;
    for (int r = 0; r < kDofs; ++r) {
      for (int c = 0; c < kDofs; ++c) {
        re[r][c] = l2r * M(r, c) + lr * C(r, c) + K(r, c);
        im[r][c] = l2i * M(r, c) + li * C(r, c);
      }
    }
  }

  // The same in the undamped modal basis, where M = I, K = diag(w2) and C is
  // `ct` = Phi^T C Phi.
  void form_modal(const Mat6& ct, const Vec6& w2, Complex lambda) {
    const double lr = lambda.real();
    const double li = lambda.imag();
    const double l2r = lr * lr - li * li;
    const double l2i = lr * li + li * lr;
    for (int r = 0; r < kDofs; ++r) {
      for (int c = 0; c < kDofs; ++c) {
        re[r][c] = lr * ct(r, c);
        im[r][c] = li * ct(r, c);
      }
      re[r][r] += l2r + w2[r];
      im[r][r] += l2i;
    }
  }

  // (Q x)_r, summed over c in order.
  [[nodiscard]] Complex times(const CVec6& x, int r) const {
    double sr = 0.0;
    double si = 0.0;
    for (int c = 0; c < kDofs; ++c) {
      sr += re[r][c] * x[c].real() - im[r][c] * x[c].imag();
      si += re[r][c] * x[c].imag() + im[r][c] * x[c].real();
    }
    return {sr, si};
  }

  // Solves Q y = b by Gaussian elimination with partial pivoting (the same pivots
  // as Eigen::PartialPivLU: the first largest modulus in the column), destroying Q.
  // A zero pivot leaves non-finite values in y, as the LU solve did.
  void solve(CVec6& y) {
    for (int k = 0; k < kDofs; ++k) {
      int p = k;
      double best = re[k][k] * re[k][k] + im[k][k] * im[k][k];
      for (int r = k + 1; r < kDofs; ++r) {
        const double m = re[r][k] * re[r][k] + im[r][k] * im[r][k];
        if (m > best) {
          best = m;
          p = r;
        }
      }
      if (p != k) {
        for (int c = k; c < kDofs; ++c) {
          std::swap(re[k][c], re[p][c]);
          std::swap(im[k][c], im[p][c]);
        }
        std::swap(bre[k], bre[p]);
        std::swap(bim[k], bim[p]);
      }
      // 1 / pivot
      const double ir = re[k][k] / best;
      const double ii = -im[k][k] / best;
      re[k][k] = ir;  // kept for the back substitution
      im[k][k] = ii;
      for (int r = k + 1; r < kDofs; ++r) {
        const double fr = re[r][k] * ir - im[r][k] * ii;
        const double fi = re[r][k] * ii + im[r][k] * ir;
        for (int c = k + 1; c < kDofs; ++c) {
          re[r][c] -= fr * re[k][c] - fi * im[k][c];
          im[r][c] -= fr * im[k][c] + fi * re[k][c];
        }
        bre[r] -= fr * bre[k] - fi * bim[k];
        bim[r] -= fr * bim[k] + fi * bre[k];
      }
    }
    for (int k = kDofs - 1; k >= 0; --k) {
      double sr = bre[k];
      double si = bim[k];
      for (int c = k + 1; c < kDofs; ++c) {
        sr -= re[k][c] * y[c].real() - im[k][c] * y[c].imag();
        si -= re[k][c] * y[c].imag() + im[k][c] * y[c].real();
      }
      y[k] = Complex(sr * re[k][k] - si * im[k][k], sr * im[k][k] + si * re[k][k]);
    }
  }
};

// Refines pair i from undamped mode i; false when it does not converge to a small
// backward error with Im(lambda) > 0. The iteration runs in the undamped modal
// basis (x = Phi y): there M = I and K = diag(w^2), so forming Q and the
// Rayleigh functional costs a third of the physical-coordinate version, and the
// seed phi_i is the unit vector e_i. The backward error is checked in physical
// coordinates.
bool refine_pair(const Mat6& M, const Mat6& C, const Mat6& K, const RealModes& real,
                 const Mat6& ct, int i, const DampedModeOptions& opt, Complex& lambda,
                 CVec6& x) {
  const Vec6& w2 = real.omega2;
  const double c = ct(i, i);  // phi^T C phi, phi^T M phi = 1
  const double disc = w2[i] - 0.25 * c * c;
  if (!(disc > 0.0)) return false;
  lambda = Complex(-0.5 * c, std::sqrt(disc));
  CVec6 y = CVec6::Zero();
  y[i] = 1.0;
  CVec6 cy = ct.col(i).cast<Complex>();  // C~ y
  QuadraticSystem q;
  for (int it = 0; it < opt.max_iterations; ++it) {
    q.form_modal(ct, w2, lambda);
    const Complex two_lambda = 2.0 * lambda;
    for (int r = 0; r < kDofs; ++r) {
      const Complex rhs = two_lambda * y[r] + cy[r];
      q.bre[r] = rhs.real();
      q.bim[r] = rhs.imag();
    }
    CVec6 sol;
    q.solve(sol);
    if (!sol.allFinite()) break;  // Q(lambda) exactly singular: lambda is already an eigenvalue
    y = sol / sol.norm();
    cy.noalias() = ct * y;
    Complex qa = 0.0;
    Complex qb = 0.0;
    Complex qc = 0.0;
    for (int r = 0; r < kDofs; ++r) {
      qa += y[r] * y[r];
      qb += y[r] * cy[r];
      qc += w2[r] * (y[r] * y[r]);
    }
    const Complex next = closest_root(qa, qb, qc, lambda);
    const double step = cabs(next - lambda);
    lambda = next;
    if (step <= 4.0 * std::numeric_limits<double>::epsilon() * cabs(lambda)) break;
  }
  x.noalias() = real.phi * y;
  x /= x.norm();
  q.form(M, C, K, lambda);
  const double scale = std::norm(lambda) * norm1(M) + std::abs(lambda) * norm1(C) + norm1(K);
  double residual = 0.0;
  double x_norm1 = 0.0;
  for (int r = 0; r < kDofs; ++r) {
    residual += cabs(q.times(x, r));
    x_norm1 += cabs(x[r]);
  }
  const double backward = residual / (x_norm1 * scale);
  if (!(backward <= opt.backward_error_tol)) return false;
  if (lambda.imag() < 0.0) {
    lambda = std::conj(lambda);
    x = x.conjugate();
  }
  return true;
}

DampedOutcome classify(const Complex* lambdas, int n) {
  for (int i = 0; i < n; ++i) {
    if (std::abs(lambdas[i].imag()) <= 1e-10 * std::abs(lambdas[i])) return DampedOutcome::overdamped;
  }
  // An eigenvalue on the imaginary axis up to rounding is an undamped mode, which is
  // valid (a setup without damping data): only growth makes the setup unstable.
  for (int i = 0; i < n; ++i) {
    if (!(lambdas[i].real() <= kUndampedTolerance * std::abs(lambdas[i]))) return DampedOutcome::unstable;
  }
  return DampedOutcome::ok;
}

bool fast_path(const Mat6& M, const Mat6& C, const Mat6& K, const RealModes& real,
               DampedModes& out, const DampedModeOptions& opt) {
  const Mat6 ct = real.phi.transpose() * C * real.phi;
  for (int i = 0; i < kDofs; ++i) {
    CVec6 x;
    if (!refine_pair(M, C, K, real, ct, i, opt, out.lambda[i], x)) {
      return false;
    }
    out.x.col(i) = x;
  }
  // Two seeds that converged to one pair would leave a pair unfound.
  for (int i = 0; i < kDofs; ++i) {
    for (int j = i + 1; j < kDofs; ++j) {
      const double scale = std::max(cabs(out.lambda[i]), cabs(out.lambda[j]));
      if (cabs(out.lambda[i] - out.lambda[j]) <= 1e-6 * scale) return false;
    }
  }
  if (classify(out.lambda.data(), kDofs) != DampedOutcome::ok) return false;

  // Normalise psi^T A psi = x^T (C + 2 lambda M) x = 1. Then the inverse of the
  // eigenvector matrix has rows psi_i^T A = [x^T (C + lambda M), x^T M], which
  // gives the modal coordinates and the exact condition number without an LU.
  std::array<double, 12> inv_col_sums{};
  double v_norm1 = 0.0;
  for (int i = 0; i < kDofs; ++i) {
    CVec6 x = out.x.col(i);
    const Complex lambda = out.lambda[i];
    const Complex n2 = x.transpose() * (C * x + (2.0 * lambda) * (M * x));
    if (!(std::abs(n2) > 0.0)) return false;
    x /= std::sqrt(n2);
    out.x.col(i) = x;
    const CVec6 mx = M * x;
    out.unit_impulse_coef[i] = x[4];  // psi^T A [0; M^-1 e5] = x^T e5
    // Unit-column scaling of psi_i and of the matching row of the inverse.
    const double psi_norm = x.norm() * std::sqrt(1.0 + std::norm(lambda));
    double x_abs_sum = 0.0;
    for (int k = 0; k < kDofs; ++k) x_abs_sum += cabs(x[k]);
    v_norm1 = std::max(v_norm1, (x_abs_sum * (1.0 + std::abs(lambda))) / psi_norm);
    const CVec6 top = C * x + lambda * mx;  // (C + lambda M) x, M and C symmetric
    for (int k = 0; k < kDofs; ++k) {
      // The conjugate pair contributes the same magnitudes: factor 2.
      inv_col_sums[k] += 2.0 * psi_norm * cabs(top[k]);
      inv_col_sums[k + 6] += 2.0 * psi_norm * cabs(mx[k]);
    }
  }
  out.cond1 = v_norm1 * *std::max_element(inv_col_sums.begin(), inv_col_sums.end());
  out.used_fallback = false;
  return true;
}

DampedOutcome full_path(const Mat6& mass_inverse, const Mat6& C, const Mat6& K,
                        DampedModeWorkspace& ws, DampedModes& out) {
  ws.state.setZero();
  ws.state.topRightCorner<6, 6>().setIdentity();
  ws.state.bottomLeftCorner<6, 6>().noalias() = -mass_inverse * K;
  ws.state.bottomRightCorner<6, 6>().noalias() = -mass_inverse * C;
  ws.eigen12.compute(ws.state, true);
  out.used_fallback = true;
  if (ws.eigen12.info() != Eigen::Success) return DampedOutcome::overdamped;
  const auto& ev = ws.eigen12.eigenvalues();
  std::array<Complex, 12> all;
  for (int i = 0; i < 12; ++i) all[i] = ev[i];
  const DampedOutcome outcome = classify(all.data(), 12);
  if (outcome != DampedOutcome::ok) return outcome;

  CMat12 v = ws.eigen12.eigenvectors();
  for (int i = 0; i < 12; ++i) v.col(i).normalize();
  // The upper members of the pairs, by ascending frequency.
  std::array<int, kDofs> upper{};
  int n = 0;
  for (int i = 0; i < 12 && n < kDofs; ++i) {
    if (ev[i].imag() > 0.0) upper[n++] = i;
  }
  if (n != kDofs) return DampedOutcome::overdamped;
  std::sort(upper.begin(), upper.end(), [&](int a, int b) { return ev[a].imag() < ev[b].imag(); });

  ws.lu12.compute(v);
  const CMat12 inv = ws.lu12.inverse();
  out.cond1 = v.cwiseAbs().colwise().sum().maxCoeff() * inv.cwiseAbs().colwise().sum().maxCoeff();
  Eigen::Matrix<Complex, 12, 1> z0 = Eigen::Matrix<Complex, 12, 1>::Zero();
  z0.tail<6>() = mass_inverse.col(4).cast<Complex>();
  const Eigen::Matrix<Complex, 12, 1> coef = inv * z0;
  for (int i = 0; i < kDofs; ++i) {
    out.lambda[i] = ev[upper[i]];
    out.x.col(i) = v.col(upper[i]).head<6>();
    out.unit_impulse_coef[i] = coef[upper[i]];
  }
  return DampedOutcome::ok;
}

}  // namespace

DampedOutcome solve_damped_modes(const Mat6& M, const Mat6& mass_inverse, const Mat6& C,
                                 const Mat6& K, const RealModes& real, DampedModeWorkspace& ws,
                                 DampedModes& out, const DampedModeOptions& options) {
  if (!options.force_fallback && fast_path(M, C, K, real, out, options)) {
    return DampedOutcome::ok;
  }
  return full_path(mass_inverse, C, K, ws, out);
}

double mac(const Eigen::Ref<const Vec6>& phi, const Eigen::Ref<const CVec6>& x) {
  const Complex d = phi.cast<Complex>().dot(x);  // conjugates phi, which is real
  return std::norm(d) / (phi.squaredNorm() * x.squaredNorm());
}

}  // namespace mountscreen
