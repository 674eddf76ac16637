// `screen analyze SETUP.toml [--json] [--trace FILE.csv [--trace-dt S]]`
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "engine/analysis/analysis.hpp"
#include "engine/cli/commands.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/model/setup_file.hpp"
#include "engine/response/time_stepping.hpp"

namespace mountscreen::cli {

namespace {

struct AnalyzeOptions {
  std::string setup_path;
  bool json = false;
  std::string trace_path;
  double trace_dt_s = 1e-4;
};

// Round-trip form: 17 significant digits; NaN (and infinities) as JSON null.
std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  return fmt::format("{:.17g}", x);
}

std::string render_json(const Analysis& a) {
  const auto& cols = quantity::columns();
  std::string out = "{";
  for (int i = 0; i < quantity::kCount; ++i) {
    out += fmt::format("\"{}\":{},", cols[i].name, json_number(a.values[i]));
  }
  out += fmt::format("\"status\":\"{}\"}}\n", to_string(a.status));
  return out;
}

std::string fixed(double x, int decimals, int width) {
  if (std::isnan(x)) return fmt::format("{:>{}}", "-", width);
  return fmt::format("{:>{}.{}f}", x, width, decimals);
}

std::string render_text(const Setup& setup, const Analysis& a) {
  namespace q = quantity;
  const Excitation& ex = setup.excitation;
  std::string out;
  out += fmt::format("Setup   {} ({} mounts, mass {} kg)\n", setup.source_name,
                     setup.mounts.size(), setup.powertrain.mass_kg);
  out += fmt::format("Status  {}", to_string(a.status));
  if (a.status == Status::ok) {
    out += fmt::format("  (damped modes: {}; eigenvector condition {:.3g})",
                       a.used_fallback ? "full 12x12 eigensolver" : "refined from undamped modes",
                       a.cond1);
  }
  out += "\n";
  if (a.status != Status::ok) {
    out += "\nEvery modal quantity and the VDV are undefined for this setup (NaN in datasets).\n";
    return out;
  }

  out += "\nModes        f [Hz]   fd [Hz]   zeta [%]   Impurity [%]\n";
  for (int m = 0; m < kDofs; ++m) {
    out += fmt::format("  {}-mode  {} {} {} {}\n", kDofNames[m], fixed(a.values[q::kF + m], 3, 9),
                       fixed(a.values[q::kFd + m], 3, 9), fixed(100.0 * a.values[q::kZeta + m], 2, 10),
                       fixed(a.values[q::kImpurity + m], 2, 14));
  }

  out += "\nParticipation factor matrix [%] (rows: DOF, columns: modes; Coupling_<MODE>_<DOF>)\n";
  out += "  DOF ";
  for (int m = 0; m < kDofs; ++m) out += fmt::format("{:>9}", fmt::format("{}-mode", kDofNames[m]));
  out += "      Sum\n";
  std::array<double, kDofs> col_sum{};
  for (int d = 0; d < kDofs; ++d) {
    out += fmt::format("  {}  ", kDofNames[d]);
    double row = 0.0;
    for (int m = 0; m < kDofs; ++m) {
      const double c = a.coupling_pct(m, d);
      row += c;
      col_sum[m] += c;
      out += fixed(c, 2, 9);
    }
    out += fixed(row, 2, 9) + "\n";
  }
  out += "  Sum ";
  for (int m = 0; m < kDofs; ++m) out += fixed(col_sum[m], 2, 9);
  out += "\n";

  out += "\nElastic axis (static torque about Y)\n";
  out += fmt::format("  EA point closest to CG  x {} mm   y {} mm   z {} mm\n",
                     fixed(a.values[q::kEaCgX], 2, 0), fixed(a.values[q::kEaCgY], 2, 0),
                     fixed(a.values[q::kEaCgZ], 2, 0));
  out += fmt::format("  EA angle to +Y          {} deg\n", fixed(a.values[q::kEaAngle], 3, 0));
  out += fmt::format("  TRA-EA angle            {} deg\n", fixed(a.values[q::kTraEaAngle], 3, 0));

  out += fmt::format("\nGamma[5][1][5] (Gamma_RY_TX_RY)  {:.6g} m/rad\n", a.gamma(4, 0, 4));
  out += fmt::format("VDV of F_x over [{}, {}] s after {} N*m*s about +Y  {:.6g} N*s^(1/4)\n",
                     ex.window_start_s, ex.window_end_s, ex.impulse_torque_y_nms, a.vdv());
  return out;
}

int run(const AnalyzeOptions& opt) {
  const Setup setup = load_setup_file(opt.setup_path);
  std::fputs(mountscreen::render_text(setup.warnings, setup.source_text).c_str(), stderr);
  const Model model(setup);
  auto ws = std::make_unique<AnalysisWorkspace>();
  Analysis a;
  analyze(model, model.mounts(), *ws, a);

  if (!opt.trace_path.empty()) {
    if (!(opt.trace_dt_s > 0.0)) {
      std::fputs("screen analyze: --trace-dt must be positive (s)\n", stderr);
      return kExitBadInput;
    }
    std::string csv = "t_s,F_x_N\n";
    const Excitation& ex = model.excitation();
    vdv_time_stepping(model.mass_inverse(), ws->K, ws->C, ex.impulse_torque_y_nms,
                      ex.window_start_s, ex.window_end_s, opt.trace_dt_s,
                      [&](double t, double f) { csv += fmt::format("{:.17g},{:.17g}\n", t, f); });
    io::write_file_atomically(opt.trace_path, csv);
  }

  const std::string report = opt.json ? render_json(a) : render_text(setup, a);
  std::fputs(report.c_str(), stdout);
  return kExitOk;
}

}  // namespace

void add_analyze_command(CLI::App& app, Dispatch& dispatch) {
  auto opt = std::make_shared<AnalyzeOptions>();
  CLI::App* sub = app.add_subcommand(
      "analyze", "Modal analysis of one setup: modes, couplings, Gamma, elastic axis, VDV");
  sub->add_option("setup", opt->setup_path, "Setup file (TOML, see docs/setup-file.md)")->required();
  sub->add_flag("--json", opt->json,
                "Print one flat JSON object keyed by the dataset column names (NaN as null)");
  sub->add_option("--trace", opt->trace_path,
                  "Write the transmitted force F_x(t) as CSV (t_s,F_x_N) by time stepping");
  sub->add_option("--trace-dt", opt->trace_dt_s, "Time step of the trace, s (default 1e-4)");
  sub->callback([opt, &dispatch] { dispatch.run = [opt] { return run(*opt); }; });
}

}  // namespace mountscreen::cli
