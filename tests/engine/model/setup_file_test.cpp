#include "engine/model/setup_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/support/setups.hpp"

namespace mountscreen {
namespace {

const char* kValid = R"([powertrain]
mass = 275.0
inertia = [[20.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 17.0]]

[[mount]]
name = "engine"
position = [-80.0, -470.0, 130.0]
stiffness = [400.0, 275.0, 450.0]
damping = [1.60, 1.10, 1.80]
)";

// Parses and expects failure; returns the diagnostics.
Diagnostics errors_of(const std::string& text) {
  try {
    parse_setup(text, "t.toml");
  } catch (const InputError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "expected an InputError for:\n" << text;
  return {};
}

TEST(SetupFile, ShippedNominalMatchesTheSpecTable) {
  const mountscreen::Setup got = load_setup_file(std::string(MOUNTSCREEN_SOURCE_DIR) + "/datasets/nominal.toml");
  const mountscreen::Setup want = fixtures::nominal_setup();
  ASSERT_EQ(got.mounts.size(), want.mounts.size());
  EXPECT_EQ(got.powertrain.mass_kg, want.powertrain.mass_kg);
  EXPECT_EQ(got.powertrain.inertia_kgm2, want.powertrain.inertia_kgm2);
  for (std::size_t i = 0; i < got.mounts.size(); ++i) {
    EXPECT_EQ(got.mounts[i].name, want.mounts[i].name);
    EXPECT_EQ(got.mounts[i].position_mm, want.mounts[i].position_mm);
    EXPECT_EQ(got.mounts[i].stiffness_n_per_mm, want.mounts[i].stiffness_n_per_mm);
    EXPECT_EQ(got.mounts[i].damping_ns_per_mm, want.mounts[i].damping_ns_per_mm);
    EXPECT_EQ(got.mounts[i].axes, Mat3::Identity());
  }
  EXPECT_EQ(got.excitation.impulse_torque_y_nms, 10.0);
  EXPECT_EQ(got.excitation.window_start_s, 0.0);
  EXPECT_EQ(got.excitation.window_end_s, 2.0);
  EXPECT_FALSE(got.source_text.empty());
}

TEST(SetupFile, DefaultsAndIntegers) {
  // Integers are accepted as numbers; [excitation] and cg are optional.
  std::string text = kValid;
  text.replace(text.find("275.0"), 5, "275");
  const mountscreen::Setup s = parse_setup(text, "t.toml");
  EXPECT_EQ(s.powertrain.mass_kg, 275.0);
  EXPECT_EQ(s.powertrain.cg_mm, Vec3::Zero());
  EXPECT_EQ(s.excitation.impulse_torque_y_nms, 10.0);
  EXPECT_EQ(s.excitation.window_end_s, 2.0);
}

TEST(SetupFile, AxesAreRowsInTheFileAndColumnsInTheModel) {
  std::string text = kValid;
  text += "axes = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]\n";
  const mountscreen::Setup s = parse_setup(text, "t.toml");
  EXPECT_EQ(s.mounts[0].axes.col(0), Vec3(0, 1, 0));  // local u
  EXPECT_EQ(s.mounts[0].axes.col(1), Vec3(-1, 0, 0));  // local v
}

TEST(SetupFile, MissingKeyIsPositionedAtTheTable) {
  std::string text = kValid;
  text.erase(text.find("stiffness"), std::string("stiffness = [400.0, 275.0, 450.0]\n").size());
  const Diagnostics ds = errors_of(text);
  ASSERT_EQ(ds.size(), 1u);
  const Diagnostic& d = ds.items()[0];
  EXPECT_EQ(d.code, "setup-missing-key");
  EXPECT_EQ(d.message, "mount 'engine' has no 'stiffness'");
  EXPECT_EQ(d.span.file, "t.toml");
  EXPECT_EQ(d.span.line, 5u);  // the [[mount]] header
  EXPECT_EQ(d.span.column, 1u);
}

TEST(SetupFile, UnknownKeySuggestsTheClosest) {
  std::string text = kValid;
  text.replace(text.find("damping"), 7, "dampnig");
  const Diagnostics ds = errors_of(text);
  ASSERT_GE(ds.size(), 1u);
  const Diagnostic& d = ds.items()[0];
  EXPECT_EQ(d.code, "setup-unknown-key");
  EXPECT_EQ(d.span.line, 9u);
  EXPECT_EQ(d.span.column, 1u);
  EXPECT_EQ(d.hint, "did you mean 'damping'?");
}

TEST(SetupFile, WrongShapeAndType) {
  std::string text = kValid;
  text.replace(text.find("[-80.0, -470.0, 130.0]"), 22, "[-80.0, -470.0]");
  Diagnostics ds = errors_of(text);
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds.items()[0].code, "setup-wrong-shape");
  EXPECT_EQ(ds.items()[0].span.line, 7u);
  EXPECT_EQ(ds.items()[0].span.column, 12u);

  text = kValid;
  text.replace(text.find("275.0"), 5, "\"heavy\"");
  ds = errors_of(text);
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds.items()[0].code, "setup-wrong-type");
  EXPECT_EQ(ds.items()[0].span.line, 2u);
}

TEST(SetupFile, PhysicalChecksArePositionedAtTheValue) {
  std::string text = kValid;
  text.replace(text.find("[400.0, 275.0, 450.0]"), 21, "[400.0, -275.0, 450.0]");
  Diagnostics ds = errors_of(text);
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds.items()[0].code, "setup-negative-stiffness");
  EXPECT_EQ(ds.items()[0].span.line, 8u);
  EXPECT_EQ(ds.items()[0].span.column, 13u);

  text = kValid;
  text += "axes = [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]\n";
  ds = errors_of(text);
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds.items()[0].code, "setup-non-orthonormal-axes");
  EXPECT_EQ(ds.items()[0].span.line, 10u);

  text = kValid;
  text.replace(text.find("[0.0, 10.0, 0.0]"), 16, "[0.0, 0.0, 0.0]");
  ds = errors_of(text);
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds.items()[0].code, "setup-singular-inertia");
  EXPECT_EQ(ds.items()[0].span.line, 3u);
}

TEST(SetupFile, SyntaxErrorIsPositioned) {
  const Diagnostics ds = errors_of("[powertrain]\nmass = = 3\n");
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds.items()[0].code, "setup-syntax");
  EXPECT_EQ(ds.items()[0].span.line, 2u);
}

TEST(SetupFile, SeveralProblemsInOneRun) {
  std::string text = kValid;
  text.replace(text.find("mass"), 4, "mas");
  text.replace(text.find("damping"), 7, "dampin");
  const Diagnostics ds = errors_of(text);
  // unknown 'mas', missing 'mass', unknown 'dampin', missing 'damping'
  EXPECT_EQ(ds.size(), 4u);
}

TEST(SetupFile, NoMountsAndUnreadable) {
  Diagnostics ds = errors_of("[powertrain]\nmass = 1.0\ninertia = [[1,0,0],[0,1,0],[0,0,1]]\n");
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds.items()[0].code, "setup-no-mounts");
  try {
    load_setup_file("/nonexistent/setup.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostics().items()[0].code, "setup-unreadable");
  }
}

// The shipped nominal setup with one value replaced; parses (valid) and returns
// its warnings.
Diagnostics warnings_of(const std::string& from, const std::string& to) {
  const std::string path = std::string(MOUNTSCREEN_SOURCE_DIR) + "/datasets/nominal.toml";
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!from.empty()) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  return parse_setup(text, "nominal.toml").warnings;
}

std::vector<std::string> codes(const Diagnostics& ds) {
  std::vector<std::string> out;
  for (const auto& d : ds) {
    EXPECT_EQ(d.severity, Severity::warning) << d.code;
    out.push_back(d.code);
  }
  return out;
}

TEST(SetupFilePlausibility, NominalSetupHasNoWarnings) {
  EXPECT_TRUE(warnings_of("", "").empty());
}

TEST(SetupFilePlausibility, MassInGramsOrTonnes) {
  const Diagnostics grams = warnings_of("mass = 275.0", "mass = 275000.0");
  EXPECT_EQ(codes(grams), std::vector<std::string>{"setup-implausible-mass"});
  EXPECT_NE(grams.items()[0].hint.find("grams"), std::string::npos);
  EXPECT_EQ(grams.items()[0].span.line, 6u);  // the `mass =` line of nominal.toml
  const Diagnostics tonnes = warnings_of("mass = 275.0", "mass = 0.275");
  ASSERT_EQ(codes(tonnes), std::vector<std::string>{"setup-implausible-mass"});
  EXPECT_NE(tonnes.items()[0].hint.find("tonnes"), std::string::npos);
}

TEST(SetupFilePlausibility, InertiaInKgSquareMillimetres) {
  // 20 kg*m^2 = 2e7 kg*mm^2: a radius of gyration of sqrt(2e7 / 275) = 270 m.
  const Diagnostics ds = warnings_of("[[20.0, 0.0, 0.0],\n           [0.0, 10.0, 0.0],\n           [0.0, 0.0, 17.0]]",
                                     "[[20e6, 0.0, 0.0],\n           [0.0, 10e6, 0.0],\n           [0.0, 0.0, 17e6]]");
  // The rotations' frequencies are 1000 times lower too (< 0.5 Hz), but one mistake
  // gets one warning.
  EXPECT_EQ(codes(ds), std::vector<std::string>{"setup-implausible-inertia"});
  EXPECT_NE(ds.items()[0].hint.find("kg*mm^2"), std::string::npos);
}

TEST(SetupFilePlausibility, MountFarFromTheCg) {
  const Diagnostics ds = warnings_of("position = [-150.0, -100.0, -70.0]", "position = [-1500.0, -3000.0, -700.0]");
  const auto c = codes(ds);
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c[0], "setup-implausible-position");
  EXPECT_NE(ds.items()[0].message.find("'rear'"), std::string::npos);
  // 3 m is the limit: sqrt(1.5^2 + 3^2 + 0.7^2) = 3.43 m is beyond it, 2.9 m is not.
  EXPECT_TRUE(warnings_of("position = [-150.0, -100.0, -70.0]", "position = [0.0, -2900.0, 0.0]")
                  .empty());
}

TEST(SetupFilePlausibility, StiffnessInNewtonsPerMetreRaisesTheFrequencies) {
  // x1000 stiffness: every frequency x sqrt(1000) = 31.6, the highest above 100 Hz.
  std::string from = "stiffness = [400.0, 275.0, 450.0]";
  const Diagnostics high = warnings_of(from, "stiffness = [400e3, 275e3, 450e3]");
  const auto ch = codes(high);
  ASSERT_EQ(ch, std::vector<std::string>{"setup-implausible-frequency"});
  EXPECT_NE(high.items()[0].message.find("above 100 Hz"), std::string::npos);
  EXPECT_NE(high.items()[0].hint.find("N/m"), std::string::npos);
}

TEST(SetupFileDocs, EverySamplingKeyAndWarningIsDocumented) {
  const auto read = [](const std::string& rel) {
    std::ifstream in(std::string(MOUNTSCREEN_SOURCE_DIR) + "/" + rel);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string doc = read("docs/setup-file.md");
  const std::string errors = read("docs/errors.md");
  for (const char* key : {"`method`", "`n`", "`seed`", "`vary.stiffness`", "`vary.damping`",
                          "`vary.position`", "`stiffness_x`", "`damping_x`", "`position_x`",
                          "`<mount>_kx`", "`<mount>_cx`", "`<mount>_x`", "[sampling.mount."}) {
    EXPECT_NE(doc.find(key), std::string::npos) << key;
  }
  // Each key the parser accepts parses, with the documented meaning.
  const mountscreen::Setup s = parse_setup(std::string(kValid) +
                                               "[sampling]\nmethod = \"lhs\"\nn = 8\nseed = 3\n"
                                               "vary.stiffness = 0.2\nvary.damping = 0\nvary.position = 5\n"
                                               "[sampling.mount.engine]\nstiffness_z = [300.0, 600.0]\n"
                                               "damping_y = false\n",
                                           "t.toml");
  EXPECT_EQ(s.sampling.method, SamplingMethod::lhs);
  EXPECT_EQ(s.sampling.n, 8u);
  EXPECT_EQ(s.sampling.vary_position_mm, 5.0);
  ASSERT_EQ(s.sampling.overrides.size(), 2u);
  for (const char* code : {"setup-implausible-mass", "setup-implausible-inertia",
                           "setup-implausible-position", "setup-implausible-frequency"}) {
    EXPECT_NE(errors.find(std::string("| `") + code + "` |"), std::string::npos) << code;
    EXPECT_NE(doc.find(code), std::string::npos) << code;
  }
}

}  // namespace
}  // namespace mountscreen
