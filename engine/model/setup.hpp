// A powertrain on its mounts, as the user wrote it: user-facing units (mm, N/mm,
// N*s/mm, kg, kg*m^2, s, N*m*s), vehicle axes (ISO 8855: X forward, Y left, Z up).
// See docs/setup-file.md for the file format and docs/physics.md for the model.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/diag/diagnostic.hpp"
#include "engine/model/types.hpp"

namespace mountscreen {

struct Powertrain {
  double mass_kg = 0.0;
  Mat3 inertia_kgm2 = Mat3::Zero();  // about the CG, vehicle axes, symmetric positive definite
  Vec3 cg_mm = Vec3::Zero();         // in the frame of the mount positions
};

struct Excitation {
  double impulse_torque_y_nms = 10.0;  // impulse of the torque about +Y, N*m*s
  double window_start_s = 0.0;         // VDV integration window [start, end], s
  double window_end_s = 2.0;
};

struct MountSpec {
  std::string name;
  Vec3 position_mm = Vec3::Zero();          // same frame as the CG
  Mat3 axes = Mat3::Identity();             // columns: local u, v, w in vehicle axes (orthonormal)
  Vec3 stiffness_n_per_mm = Vec3::Zero();   // along local u, v, w
  Vec3 damping_ns_per_mm = Vec3::Zero();    // along local u, v, w
};

// How one sampled parameter varies around its nominal value.
struct ParameterRange {
  enum class Kind {
    relative,  // uniform in [(1 - a), (1 + a)] x nominal (stiffness, damping)
    plus_minus,  // uniform in [nominal - a, nominal + a] (positions, mm)
    absolute,  // uniform in [a, b], in the parameter's unit
    fixed,     // held at the nominal value
  };
  Kind kind = Kind::fixed;
  double a = 0.0;
  double b = 0.0;
};

enum class SamplingMethod { mc, lhs, sobol };
std::string_view to_string(SamplingMethod m);

// The design of experiments of a setup file's [sampling] table (docs/setup-file.md).
struct SamplingSpec {
  SamplingMethod method = SamplingMethod::mc;
  std::uint64_t n = 100000;
  std::uint64_t seed = 1;
  double vary_stiffness = 0.5;   // relative half-range of every mount stiffness
  double vary_damping = 0.5;     // relative half-range of every mount damping
  double vary_position_mm = 0.0; // +- mm of every mount coordinate (0: fixed)
  struct Override {
    std::string mount;      // mount name
    std::string parameter;  // stiffness_x .. damping_z, position_x .. position_z
    ParameterRange range;
    std::string span_key;   // key into Setup::spans
  };
  std::vector<Override> overrides;
};

struct Setup {
  Powertrain powertrain;
  Excitation excitation;
  std::vector<MountSpec> mounts;
  SamplingSpec sampling;        // defaults when the file has no [sampling]
  bool has_sampling = false;    // the file had a [sampling] table
  std::string source_name;  // file the setup came from ("" when built in code)
  std::string source_text;  // its full text, kept for provenance and diagnostics
  // Where each value was written, keyed "powertrain.mass", "mount.0.stiffness",
  // "mount.0" (the table) ...; empty for setups built in code.
  std::map<std::string, SourceSpan> spans;
  // Warnings found when the file was read (plausibility: values that look like a
  // wrong unit); the setup is valid regardless. Empty for setups built in code.
  Diagnostics warnings;

  // The span recorded for `key`, else the span of the whole file.
  [[nodiscard]] SourceSpan span_of(const std::string& key) const;
};

// Checks the physical validity of a setup: at least one mount, unique mount names
// that are identifiers, finite values, mass > 0, symmetric positive-definite
// inertia, non-negative stiffness and damping, orthonormal mount axes, a window with
// 0 <= start < end. Returns every problem found, positioned with `spans`.
Diagnostics validate(const Setup& setup);

}  // namespace mountscreen
