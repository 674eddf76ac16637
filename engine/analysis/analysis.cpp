#include "engine/analysis/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "engine/axes/elastic_axis.hpp"
#include "engine/modal/naming.hpp"
#include "engine/modal/participation.hpp"
#include "engine/model/assembly.hpp"
#include "engine/response/vdv_exact.hpp"

namespace mountscreen {

std::string_view to_string(Status s) {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::K_not_pd:
      return "K_not_pd";
    case Status::overdamped:
      return "overdamped";
    case Status::unstable:
      return "unstable";
    case Status::ill_conditioned:
      return "ill_conditioned";
  }
  return "ok";
}

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void invalidate(Analysis& out, Status s) {
  out.status = s;
  out.values.fill(std::numeric_limits<double>::quiet_NaN());
}

}  // namespace

void analyze(const Model& model, std::span<const MountSI> mounts, AnalysisWorkspace& ws,
             Analysis& out) {
  namespace q = quantity;
  ++ws.analyses;
  out.used_fallback = false;
  out.cond1 = std::numeric_limits<double>::quiet_NaN();
  const Mat6& M = model.mass_matrix();

  assemble_stiffness_damping(mounts, ws.K, ws.C);
  solve_real_modes(M, model.mass_cholesky_inverse(), ws.K, ws.real_ws, ws.modes);
  ws.k_llt.compute(ws.K);
  if (!k_positive_definite(ws.modes.omega2) || ws.k_llt.info() != Eigen::Success) {
    invalidate(out, Status::K_not_pd);
    return;
  }

  // Name the modes: the one-to-one assignment of modes (ascending frequency) to DOF
  // names maximising the summed participation.
  const Mat6 p_freq = participation(ws.modes.phi, ws.modes.phi_l);
  const std::array<int, kDofs> dof_of_mode = best_assignment(p_freq);
  for (int m = 0; m < kDofs; ++m) ws.mode_of_dof[dof_of_mode[m]] = m;
  for (int d = 0; d < kDofs; ++d) {
    ws.phi_r.col(d) = ws.modes.phi.col(ws.mode_of_dof[d]);
    ws.phi_l.row(d) = ws.modes.phi_l.row(ws.mode_of_dof[d]);
  }

  const DampedOutcome damped = solve_damped_modes(M, model.mass_inverse(), ws.C, ws.K, ws.modes,
                                                  ws.damped_ws, ws.damped, ws.damped_options);
  out.used_fallback = ws.damped.used_fallback;
  if (ws.damped.used_fallback) ++ws.fallbacks;
  if (damped == DampedOutcome::overdamped) return invalidate(out, Status::overdamped);
  if (damped == DampedOutcome::unstable) return invalidate(out, Status::unstable);
  out.cond1 = ws.damped.cond1;
  if (!(ws.damped.cond1 <= kIllConditionedLimit)) return invalidate(out, Status::ill_conditioned);

  // Match damped pairs (ascending damped frequency) to the named modes by MAC.
  std::array<int, kDofs> by_freq;
  for (int i = 0; i < kDofs; ++i) by_freq[i] = i;
  std::sort(by_freq.begin(), by_freq.end(), [&](int a, int b) {
    return std::abs(ws.damped.lambda[a].imag()) < std::abs(ws.damped.lambda[b].imag());
  });
  Mat6 mac_score;
  for (int d = 0; d < kDofs; ++d) {
    for (int c = 0; c < kDofs; ++c) mac_score(d, c) = mac(ws.phi_r.col(d), ws.damped.x.col(by_freq[c]));
  }
  const std::array<int, kDofs> mode_of_pair = best_assignment(mac_score);
  for (int c = 0; c < kDofs; ++c) ws.pair_of_mode[mode_of_pair[c]] = by_freq[c];

  out.status = Status::ok;
  auto& v = out.values;
  for (int d = 0; d < kDofs; ++d) {
    v[q::kF + d] = std::sqrt(ws.modes.omega2[ws.mode_of_dof[d]]) / kTwoPi;
    const Complex lambda = ws.damped.lambda[ws.pair_of_mode[d]];
    v[q::kFd + d] = std::abs(lambda.imag()) / kTwoPi;
    // An undamped mode within rounding of the imaginary axis has zeta exactly 0, not
    // a signed rounding error.
    const bool undamped = std::abs(lambda.real()) <= kUndampedTolerance * std::abs(lambda);
    v[q::kZeta + d] = undamped ? 0.0 : -lambda.real() / std::abs(lambda);
  }
  const Mat6 p = participation(ws.phi_r, ws.phi_l);  // p(dof, mode), named order
  for (int m = 0; m < kDofs; ++m) {
    for (int d = 0; d < kDofs; ++d) v[q::coupling(m, d)] = 100.0 * p(d, m);
    v[q::kImpurity + m] = 100.0 - v[q::coupling(m, m)];
  }
  gamma_tensor(ws.phi_r, ws.phi_l, std::span<double, kGammaSize>(v.data() + q::kGamma, kGammaSize));

  const ElasticAxis ea = elastic_axis_torque_y(ws.k_llt, model.inertia_inverse());
  v[q::kEaCgX] = ea.point_m.x() * kMToMm;
  v[q::kEaCgY] = ea.point_m.y() * kMToMm;
  v[q::kEaCgZ] = ea.point_m.z() * kMToMm;
  v[q::kEaAngle] = ea.ea_angle_deg;
  v[q::kTraEaAngle] = ea.tra_ea_angle_deg;

  const Excitation& ex = model.excitation();
  ws.force = force_modes(ws.damped, ws.K, ws.C, ex.impulse_torque_y_nms);
  v[q::kVdv] = vdv_exact(ws.force, ex.window_start_s, ex.window_end_s);
}

Analysis analyze(const Model& model) {
  auto ws = std::make_unique<AnalysisWorkspace>();
  Analysis out;
  analyze(model, model.mounts(), *ws, out);
  return out;
}

}  // namespace mountscreen
