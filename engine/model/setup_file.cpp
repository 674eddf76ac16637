#include "engine/model/setup_file.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>
#include <vector>

#include "engine/diag/suggest.hpp"
#include "engine/model/assembly.hpp"

namespace mountscreen {

namespace {

std::string_view type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time:
      return "a date/time";
    default:
      return "nothing";
  }
}

class Loader {
 public:
  Loader(std::string_view text, std::string_view name) : name_(name) {
    setup_.source_name = std::string(name);
    setup_.source_text = std::string(text);
  }

  Setup run() {
    toml::table root;
    try {
      root = toml::parse(setup_.source_text, name_);
    } catch (const toml::parse_error& e) {
      Diagnostic d;
      d.code = "setup-syntax";
      d.span = span(e.source());
      d.message = fmt::format("not valid TOML: {}", e.description());
      d.hint = "see docs/setup-file.md for the format";
      diags_.add(std::move(d));
      throw InputError(std::move(diags_), setup_.source_text);
    }
    setup_.spans["mount"] = span(root.source());

    check_keys(root, {"powertrain", "excitation", "mount", "sampling"}, "the top level");
    if (const toml::table* pt = table_at(root, "powertrain", "", true)) load_powertrain(*pt);
    if (const toml::table* ex = table_at(root, "excitation", "", false)) load_excitation(*ex);
    load_mounts(root);
    if (const toml::table* sa = table_at(root, "sampling", "", false)) load_sampling(*sa);

    if (!diags_.has_errors()) diags_.append(validate(setup_));
    if (diags_.has_errors()) throw InputError(std::move(diags_), setup_.source_text);
    setup_.warnings = plausibility_warnings(setup_);
    return std::move(setup_);
  }

 private:
  SourceSpan span(const toml::source_region& r) const {
    SourceSpan s;
    s.file = name_;
    s.line = r.begin.line;
    s.column = r.begin.column;
    if (r.end.line == r.begin.line && r.end.column > r.begin.column) {
      s.length = r.end.column - r.begin.column;
    }
    return s;
  }

  void error(std::string code, SourceSpan where, std::string message, std::string hint = {},
             std::vector<std::string> candidates = {}) {
    Diagnostic d;
    d.code = std::move(code);
    d.span = std::move(where);
    d.message = std::move(message);
    d.hint = std::move(hint);
    d.candidates = std::move(candidates);
    diags_.add(std::move(d));
  }

  void check_keys(const toml::table& t, std::vector<std::string> allowed, const std::string& where) {
    for (auto&& [key, node] : t) {
      const std::string k(key.str());
      if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
      std::string hint;
      if (auto m = closest_match(k, allowed)) hint = fmt::format("did you mean '{}'?", *m);
      else hint = fmt::format("allowed here: {}", fmt::join(allowed, ", "));
      error("setup-unknown-key", span(key.source()),
            fmt::format("unknown key '{}' in {}", k, where), hint, allowed);
    }
  }

  // The sub-table `key` of `t`; reports a missing or mistyped one.
  const toml::table* table_at(const toml::table& t, std::string_view key, const std::string& who,
                              bool required) {
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      if (required) {
        error("setup-missing-key", span(t.source()),
              fmt::format("the setup has no [{}] table{}", key, who),
              "see docs/setup-file.md for the required tables");
      }
      return nullptr;
    }
    if (const toml::table* tt = n->as_table()) return tt;
    error("setup-wrong-type", span(n->source()),
          fmt::format("'{}' must be a table, found {}", key, type_name(*n)));
    return nullptr;
  }

  // A number; `unit` names the expected unit in messages.
  std::optional<double> number(const toml::table& t, std::string_view key, const std::string& path,
                               const std::string& who, std::string_view unit, bool required) {
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      if (required) {
        error("setup-missing-key", span(t.source()), fmt::format("{} has no '{}'", who, key),
              fmt::format("add `{} = <number>` ({})", key, unit));
      }
      return std::nullopt;
    }
    setup_.spans[path] = span(n->source());
    if (!n->is_number()) {
      error("setup-wrong-type", span(n->source()),
            fmt::format("'{}' of {} must be a number ({}), found {}", key, who, unit, type_name(*n)));
      return std::nullopt;
    }
    return n->value<double>();
  }

  // An array of `count` numbers.
  template <int N>
  std::optional<Eigen::Matrix<double, N, 1>> vector(const toml::node& n, std::string_view key,
                                                    const std::string& who, std::string_view unit) {
    const toml::array* a = n.as_array();
    if (a == nullptr) {
      error("setup-wrong-type", span(n.source()),
            fmt::format("'{}' of {} must be an array of {} numbers ({}), found {}", key, who, N,
                        unit, type_name(n)));
      return std::nullopt;
    }
    if (a->size() != static_cast<std::size_t>(N)) {
      error("setup-wrong-shape", span(n.source()),
            fmt::format("'{}' of {} must have {} numbers ({}), found {}", key, who, N, unit,
                        a->size()));
      return std::nullopt;
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      const toml::node* ep = a->get(static_cast<std::size_t>(i));
      if (ep == nullptr) return std::nullopt;
      const toml::node& e = *ep;
      if (!e.is_number()) {
        error("setup-wrong-type", span(e.source()),
              fmt::format("element {} of '{}' of {} must be a number ({}), found {}", i + 1, key,
                          who, unit, type_name(e)));
        return std::nullopt;
      }
      v[i] = e.value<double>().value_or(0.0);
    }
    return v;
  }

  template <int N>
  std::optional<Eigen::Matrix<double, N, 1>> vector_at(const toml::table& t, std::string_view key,
                                                       const std::string& path,
                                                       const std::string& who,
                                                       std::string_view unit, bool required) {
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      if (required) {
        error("setup-missing-key", span(t.source()), fmt::format("{} has no '{}'", who, key),
              fmt::format("add `{} = [{}]` ({})", key, N == 2 ? "a, b" : "x, y, z", unit));
      }
      return std::nullopt;
    }
    setup_.spans[path] = span(n->source());
    return vector<N>(*n, key, who, unit);
  }

  std::optional<Mat3> matrix_at(const toml::table& t, std::string_view key, const std::string& path,
                                const std::string& who, std::string_view unit, bool required) {
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      if (required) {
        error("setup-missing-key", span(t.source()), fmt::format("{} has no '{}'", who, key),
              fmt::format("add `{} = [[..], [..], [..]]` ({})", key, unit));
      }
      return std::nullopt;
    }
    setup_.spans[path] = span(n->source());
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != 3) {
      error(a == nullptr ? "setup-wrong-type" : "setup-wrong-shape", span(n->source()),
            fmt::format("'{}' of {} must be a 3x3 array of numbers ({}), {}", key, who, unit,
                        a == nullptr ? fmt::format("found {}", type_name(*n))
                                     : fmt::format("found {} rows", a->size())));
      return std::nullopt;
    }
    Mat3 m;
    for (int r = 0; r < 3; ++r) {
      const toml::node* rn = a->get(static_cast<std::size_t>(r));
      if (rn == nullptr) return std::nullopt;
      auto row = vector<3>(*rn, fmt::format("{}[{}]", key, r + 1), who, unit);
      if (!row) return std::nullopt;
      m.row(r) = row->transpose();
    }
    return m;
  }

  void load_powertrain(const toml::table& pt) {
    const std::string who = "[powertrain]";
    check_keys(pt, {"mass", "inertia", "cg"}, who);
    if (auto m = number(pt, "mass", "powertrain.mass", who, "kg", true)) setup_.powertrain.mass_kg = *m;
    if (auto j = matrix_at(pt, "inertia", "powertrain.inertia", who, "kg*m^2", true)) {
      setup_.powertrain.inertia_kgm2 = *j;
    }
    if (auto cg = vector_at<3>(pt, "cg", "powertrain.cg", who, "mm", false)) {
      setup_.powertrain.cg_mm = *cg;
    }
  }

  void load_excitation(const toml::table& ex) {
    const std::string who = "[excitation]";
    check_keys(ex, {"impulse_torque_y", "vdv_window"}, who);
    if (auto h = number(ex, "impulse_torque_y", "excitation.impulse_torque_y", who, "N*m*s", false)) {
      setup_.excitation.impulse_torque_y_nms = *h;
    }
    if (auto w = vector_at<2>(ex, "vdv_window", "excitation.vdv_window", who, "s", false)) {
      setup_.excitation.window_start_s = (*w)[0];
      setup_.excitation.window_end_s = (*w)[1];
    }
  }

  void load_mounts(const toml::table& root) {
    const toml::node* n = root.get("mount");
    if (n == nullptr) return;  // validate() reports setup-no-mounts
    const toml::array* arr = n->as_array();
    if (arr == nullptr || !arr->is_array_of_tables()) {
      error("setup-wrong-type", span(n->source()),
            "'mount' must be an array of tables, written as [[mount]] sections");
      return;
    }
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::node* tn = arr->get(i);
      const toml::table* tp = tn != nullptr ? tn->as_table() : nullptr;
      if (tp == nullptr) continue;
      const toml::table& t = *tp;
      const std::string path = fmt::format("mount.{}", i);
      setup_.spans[path] = span(t.source());
      MountSpec m;
      std::string who = fmt::format("mount #{}", i + 1);
      if (const toml::node* nm = t.get("name")) {
        setup_.spans[path + ".name"] = span(nm->source());
        if (auto s = nm->value<std::string>()) {
          m.name = *s;
          who = fmt::format("mount '{}'", m.name);
        } else {
          error("setup-wrong-type", span(nm->source()),
                fmt::format("'name' of {} must be a string, found {}", who, type_name(*nm)));
        }
      } else {
        error("setup-missing-key", span(t.source()), fmt::format("{} has no 'name'", who),
              "add `name = \"engine\"`");
      }
      check_keys(t, {"name", "position", "stiffness", "damping", "axes"}, fmt::format("[[mount]] {}", who));
      if (auto p = vector_at<3>(t, "position", path + ".position", who, "mm", true)) m.position_mm = *p;
      if (auto k = vector_at<3>(t, "stiffness", path + ".stiffness", who, "N/mm", true)) {
        m.stiffness_n_per_mm = *k;
      }
      if (auto c = vector_at<3>(t, "damping", path + ".damping", who, "N*s/mm", true)) {
        m.damping_ns_per_mm = *c;
      }
      // The file lists the local axes as rows (u, v, w); the model keeps them as columns.
      if (auto ax = matrix_at(t, "axes", path + ".axes", who, "unit vectors", false)) {
        m.axes = ax->transpose();
      }
      setup_.mounts.push_back(std::move(m));
    }
  }

  std::optional<std::int64_t> integer(const toml::table& t, std::string_view key,
                                     const std::string& path, const std::string& who) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return std::nullopt;
    setup_.spans[path] = span(n->source());
    if (!n->is_integer()) {
      error("setup-wrong-type", span(n->source()),
            fmt::format("'{}' of {} must be a whole number, found {}", key, who,
                        n->is_floating_point() ? "a fractional number" : type_name(*n)));
      return std::nullopt;
    }
    return n->value<std::int64_t>();
  }

  // A sampled parameter's range: a number (relative half-range, or +- mm for
  // positions), [lo, hi] (absolute), or 0 / false (held fixed).
  std::optional<ParameterRange> range(const toml::node& n, bool position, const std::string& what) {
    ParameterRange r;
    if (const auto* b = n.as_boolean()) {
      if (b->get()) {
        error("setup-wrong-type", span(n.source()),
              fmt::format("{} cannot be `true`; give a half-range, [lo, hi] or false", what));
        return std::nullopt;
      }
      return r;  // fixed
    }
    if (n.is_number()) {
      const double a = n.value<double>().value_or(0.0);
      r.kind = a == 0.0 ? ParameterRange::Kind::fixed
                        : (position ? ParameterRange::Kind::plus_minus : ParameterRange::Kind::relative);
      r.a = a;
      return r;
    }
    if (auto v = vector<2>(n, what, "[sampling]", position ? "mm" : "parameter unit")) {
      r.kind = ParameterRange::Kind::absolute;
      r.a = (*v)[0];
      r.b = (*v)[1];
      return r;
    }
    return std::nullopt;
  }

  void load_sampling(const toml::table& sa) {
    setup_.has_sampling = true;
    SamplingSpec& spec = setup_.sampling;
    const std::string who = "[sampling]";
    check_keys(sa, {"method", "n", "seed", "vary", "mount"}, who);
    if (const toml::node* m = sa.get("method")) {
      setup_.spans["sampling.method"] = span(m->source());
      const std::string v = m->value<std::string>().value_or("");
      if (v == "mc") spec.method = SamplingMethod::mc;
      else if (v == "lhs") spec.method = SamplingMethod::lhs;
      else if (v == "sobol") spec.method = SamplingMethod::sobol;
      else {
        error("setup-invalid-value", span(m->source()),
              fmt::format("sampling method must be \"mc\", \"lhs\" or \"sobol\""),
              "mc: uniform random; lhs: Latin hypercube; sobol: Sobol low-discrepancy points");
      }
    }
    if (auto n = integer(sa, "n", "sampling.n", who)) {
      if (*n < 1) {
        error("setup-invalid-value", setup_.spans["sampling.n"], "sampling n must be at least 1");
      } else {
        spec.n = static_cast<std::uint64_t>(*n);
      }
    }
    if (auto seed = integer(sa, "seed", "sampling.seed", who)) {
      if (*seed < 0) {
        error("setup-invalid-value", setup_.spans["sampling.seed"], "sampling seed must be >= 0");
      } else {
        spec.seed = static_cast<std::uint64_t>(*seed);
      }
    }
    if (const toml::table* vary = table_at(sa, "vary", " in [sampling]", false)) {
      check_keys(*vary, {"stiffness", "damping", "position"}, "[sampling] vary");
      if (auto v = number(*vary, "stiffness", "sampling.vary.stiffness", "[sampling] vary", "relative half-range", false)) spec.vary_stiffness = *v;
      if (auto v = number(*vary, "damping", "sampling.vary.damping", "[sampling] vary", "relative half-range", false)) spec.vary_damping = *v;
      if (auto v = number(*vary, "position", "sampling.vary.position", "[sampling] vary", "mm", false)) spec.vary_position_mm = *v;
    }
    if (const toml::table* mounts = table_at(sa, "mount", " in [sampling]", false)) {
      std::vector<std::string> names;
      for (const auto& m : setup_.mounts) names.push_back(m.name);
      static const std::vector<std::string> kParams = {
          "stiffness_x", "stiffness_y", "stiffness_z", "damping_x", "damping_y",
          "damping_z", "position_x", "position_y", "position_z"};
      for (auto&& [key, node] : *mounts) {
        const std::string mount(key.str());
        if (std::find(names.begin(), names.end(), mount) == names.end()) {
          std::string hint = "sampling overrides name a [[mount]] of this file";
          if (auto c = closest_match(mount, names)) hint = fmt::format("did you mean '{}'?", *c);
          error("setup-unknown-mount", span(key.source()),
                fmt::format("[sampling.mount.{}] names no mount of this setup", mount), hint, names);
          continue;
        }
        const toml::table* t = node.as_table();
        if (t == nullptr) {
          error("setup-wrong-type", span(node.source()),
                fmt::format("[sampling.mount.{}] must be a table", mount));
          continue;
        }
        check_keys(*t, kParams, fmt::format("[sampling.mount.{}]", mount));
        for (auto&& [pkey, pnode] : *t) {
          const std::string param(pkey.str());
          if (std::find(kParams.begin(), kParams.end(), param) == kParams.end()) continue;
          const std::string path = fmt::format("sampling.mount.{}.{}", mount, param);
          setup_.spans[path] = span(pnode.source());
          if (auto r = range(pnode, param.starts_with("position"), param)) {
            spec.overrides.push_back({mount, param, *r, path});
          }
        }
      }
    }
  }

  std::string name_;
  Setup setup_;
  Diagnostics diags_;
};

// Plausible ranges for a passenger-car or light-truck powertrain; a value outside
// them is far more often a unit slip than a real design.
constexpr double kMassMinKg = 10.0;
constexpr double kMassMaxKg = 2000.0;
constexpr double kGyrationMinM = 0.02;
constexpr double kGyrationMaxM = 2.0;
constexpr double kMountDistanceMaxMm = 3000.0;
constexpr double kFrequencyMinHz = 0.5;
constexpr double kFrequencyMaxHz = 100.0;

}  // namespace

Diagnostics plausibility_warnings(const Setup& setup) {
  Diagnostics out;
  auto warn = [&](std::string code, const std::string& key, std::string message, std::string hint) {
    Diagnostic d;
    d.code = std::move(code);
    d.severity = Severity::warning;
    d.span = setup.span_of(key);
    d.message = std::move(message);
    d.hint = std::move(hint);
    out.add(std::move(d));
  };
  const Powertrain& pt = setup.powertrain;
  const double m = pt.mass_kg;
  if (m < kMassMinKg) {
    warn("setup-implausible-mass", "powertrain.mass",
         fmt::format("powertrain mass {} kg is below {} kg", m, kMassMinKg),
         "mass is in kg: was it written in tonnes (275 kg = 0.275 t)?");
  } else if (m > kMassMaxKg) {
    warn("setup-implausible-mass", "powertrain.mass",
         fmt::format("powertrain mass {} kg is above {} kg", m, kMassMaxKg),
         "mass is in kg: was it written in grams, or as a weight in N (275 kg weighs 2698 N)?");
  }

  // The radius of gyration follows from the mass: a mass in the wrong unit would set
  // it off too, and one mistake gets one warning.
  const Eigen::SelfAdjointEigenSolver<Mat3> inertia(pt.inertia_kgm2, Eigen::EigenvaluesOnly);
  const Vec3 moments = inertia.eigenvalues();  // ascending, > 0 for a valid setup
  const double r_min = std::sqrt(moments[0] / m);
  const double r_max = std::sqrt(moments[2] / m);
  if (!out.empty()) {
    // the mass is off already
  } else if (r_max > kGyrationMaxM) {
    warn("setup-implausible-inertia", "powertrain.inertia",
         fmt::format("the largest principal inertia, {:.6g} kg*m^2, is that of a {} kg body with a "
                     "radius of gyration of {:.3g} m (a powertrain has 0.1 to 0.5 m)",
                     moments[2], m, r_max),
         "inertia is in kg*m^2: was it written in kg*mm^2 (1e6 times larger) or kg*cm^2 (1e4)?");
  } else if (r_min < kGyrationMinM) {
    warn("setup-implausible-inertia", "powertrain.inertia",
         fmt::format("the smallest principal inertia, {:.6g} kg*m^2, is that of a {} kg body with a "
                     "radius of gyration of {:.3g} m (a powertrain has 0.1 to 0.5 m)",
                     moments[0], m, r_min),
         "inertia is in kg*m^2 and mass in kg: was one of them written in another unit "
         "(t*m^2, or the mass in grams)?");
  }

  for (std::size_t i = 0; i < setup.mounts.size(); ++i) {
    const MountSpec& mount = setup.mounts[i];
    const double d_mm = (mount.position_mm - pt.cg_mm).norm();
    if (d_mm > kMountDistanceMaxMm) {
      warn("setup-implausible-position", fmt::format("mount.{}.position", i),
           fmt::format("mount '{}' is {:.4g} m from the CG", mount.name, d_mm * kMmToM),
           "positions and cg are in mm, in one frame: were the positions written in 1/10 mm or "
           "µm, or given from the vehicle origin while cg was left at 0?");
    }
  }
  // The frequencies follow from all of the above: when one of them is off already,
  // they add nothing to its warning.
  if (!out.empty()) return out;

  // Undamped natural frequencies of K phi = w^2 M phi; a setup whose K is singular is
  // left to the analysis (status K_not_pd).
  std::vector<MountSI> mounts;
  mounts.reserve(setup.mounts.size());
  for (const MountSpec& spec : setup.mounts) mounts.push_back(to_si(spec, pt.cg_mm));
  Mat6 K, C;
  assemble_stiffness_damping(mounts, K, C);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Mat6> modes(K, mass_matrix(m, pt.inertia_kgm2),
                                                             Eigen::EigenvaluesOnly);
  if (modes.info() == Eigen::Success) {
    const Vec6 w2 = modes.eigenvalues();  // ascending
    constexpr double kTwoPi = 6.283185307179586;
    if (w2[0] > 1e-9 * w2[5]) {
      const double f_low = std::sqrt(w2[0]) / kTwoPi;
      const double f_high = std::sqrt(w2[5]) / kTwoPi;
      if (f_high > kFrequencyMaxHz) {
        warn("setup-implausible-frequency", "mount.0.stiffness",
             fmt::format("the highest undamped natural frequency is {:.4g} Hz, above {} Hz",
                         f_high, kFrequencyMaxHz),
             "stiffness is in N/mm: was it written in N/m (1000 times larger)? Also check the "
             "mass (kg) and inertia (kg*m^2)");
      }
      if (f_low < kFrequencyMinHz) {
        warn("setup-implausible-frequency", "mount.0.stiffness",
             fmt::format("the lowest undamped natural frequency is {:.4g} Hz, below {} Hz",
                         f_low, kFrequencyMinHz),
             "stiffness is in N/mm: was it written in kN/mm (1000 times smaller)? Also check the "
             "mass (kg) and inertia (kg*m^2)");
      }
    }
  }
  return out;
}

Setup parse_setup(std::string_view text, std::string_view source_name) {
  return Loader(text, source_name).run();
}

Setup load_setup_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Diagnostic d;
    d.code = "setup-unreadable";
    d.span.file = path;
    d.message = fmt::format("cannot open setup file '{}'", path);
    d.hint = "check the path; setup files are TOML (see docs/setup-file.md)";
    throw InputError(std::move(d));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_setup(ss.str(), path);
}

}  // namespace mountscreen
