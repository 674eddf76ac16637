// The whole modal analysis of one setup, per docs/physics.md:
//   assemble M, K, C -> undamped modes and their one-to-one naming -> Coupling,
//   Impurity, Gamma -> damped modes matched to the named modes by MAC -> elastic
//   axis -> transmitted force F_x and its exact VDV.
//
// A `Model` is immutable; an `AnalysisWorkspace` holds every scratch matrix and
// solver, so that analysing one setup after another does not allocate. A workspace
// belongs to one thread at a time.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "engine/analysis/quantities.hpp"
#include "engine/modal/damped_modes.hpp"
#include "engine/modal/real_modes.hpp"
#include "engine/model/model.hpp"
#include "engine/response/force.hpp"

namespace mountscreen {

// Checked in this order; a setup that is not `ok` has NaN quantities.
enum class Status : std::uint8_t {
  ok,
  K_not_pd,         // stiffness matrix not positive definite (e.g. too few mounts)
  overdamped,       // a damped eigenvalue with |Im lambda| <= 1e-10 |lambda|
  unstable,         // a damped eigenvalue with Re lambda > 1e-12 |lambda| (0 is undamped, ok)
  ill_conditioned,  // 1-norm condition of the unit-column eigenvector matrix > 1e8
};
inline constexpr int kStatusCount = 5;
inline constexpr double kIllConditionedLimit = 1e8;

std::string_view to_string(Status s);

struct Analysis {
  Status status = Status::ok;
  std::array<double, quantity::kCount> values{};  // layout: quantities.hpp
  double cond1 = 0.0;          // eigenvector condition number (NaN if not reached)
  bool used_fallback = false;  // damped modes came from the full 12x12 solver

  [[nodiscard]] double f_hz(int mode) const { return values[quantity::kF + mode]; }
  [[nodiscard]] double coupling_pct(int mode, int dof) const {
    return values[quantity::coupling(mode, dof)];
  }
  [[nodiscard]] double gamma(int mode, int out, int in) const {
    return values[quantity::gamma(mode, out, in)];
  }
  [[nodiscard]] double vdv() const { return values[quantity::kVdv]; }
};

struct AnalysisWorkspace {
  Mat6 K, C;                  // N/m.., N*s/m.. of the last setup
  RealModeWorkspace real_ws;
  RealModes modes;            // ascending frequency
  std::array<int, kDofs> mode_of_dof{};  // named mode d -> index into `modes`
  Mat6 phi_r, phi_l;          // named order: column / row d is the mode named d
  DampedModeWorkspace damped_ws;
  DampedModes damped;         // pairs as solved
  std::array<int, kDofs> pair_of_mode{};  // named mode d -> index into `damped`
  Eigen::LLT<Mat6> k_llt;
  ForceModes force;
  DampedModeOptions damped_options;
  // Counters over the workspace's life, for benchmarks and reports.
  std::int64_t analyses = 0;
  std::int64_t fallbacks = 0;
};

// Analyses `model` with the mount parameters `mounts` (the model's own mounts or a
// sampler's variant of them, same count and order). Never allocates.
void analyze(const Model& model, std::span<const MountSI> mounts, AnalysisWorkspace& ws,
             Analysis& out);

// Convenience: the model's nominal mounts and a fresh workspace.
Analysis analyze(const Model& model);

}  // namespace mountscreen
