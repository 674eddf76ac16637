// Helpers shared by the dataset I/O tests: fixture paths, reading files, comparing
// a summary with a fixture's .expect.json, and catching InputError diagnostics.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/diag/diagnostic.hpp"
#include "tests/support/files.hpp"

namespace mountscreen::io::test {

inline std::string fixture(const std::string& name) {
  return std::string(MOUNTSCREEN_TEST_DATA_DIR) + "/parquet/" + name;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Differences between two summaries: exact, except numbers at a key "sum", which
// may differ by a relative 1e-9 (the fixtures README's tolerance for float sums).
inline void diff_json(const nlohmann::json& got, const nlohmann::json& want,
                      const std::string& path, std::vector<std::string>& out) {
  if (got.is_number() && want.is_number()) {
    const double a = got.get<double>(), b = want.get<double>();
    if (a == b) return;
    if (path.ends_with(".sum") && std::fabs(a - b) <= 1e-9 * std::max(std::fabs(a), std::fabs(b)))
      return;
    out.push_back(path + ": " + got.dump() + " != " + want.dump());
    return;
  }
  if (got.type() != want.type()) {
    out.push_back(path + ": " + got.dump() + " != " + want.dump());
    return;
  }
  if (got.is_object()) {
    for (auto it = want.begin(); it != want.end(); ++it) {
      if (!got.contains(it.key())) {
        out.push_back(path + "." + it.key() + " missing");
      } else {
        diff_json(got[it.key()], it.value(), path + "." + it.key(), out);
      }
    }
    for (auto it = got.begin(); it != got.end(); ++it) {
      if (!want.contains(it.key())) out.push_back(path + "." + it.key() + " unexpected");
    }
    return;
  }
  if (got.is_array()) {
    if (got.size() != want.size()) {
      out.push_back(path + ": " + std::to_string(got.size()) + " elements, want " +
                    std::to_string(want.size()));
      return;
    }
    for (std::size_t i = 0; i < got.size(); ++i)
      diff_json(got[i], want[i], path + "[" + std::to_string(i) + "]", out);
    return;
  }
  if (got != want) out.push_back(path + ": " + got.dump() + " != " + want.dump());
}

// The expected summary of a fixture: its .expect.json without the non-summary keys.
inline nlohmann::json expected_summary(const std::string& name) {
  nlohmann::json j = nlohmann::json::parse(read_file(fixture(name + ".expect.json")));
  j.erase("fixture");
  j.erase("queries");
  return j;
}

// Runs `f`, which must throw InputError; returns its first diagnostic.
inline Diagnostic expect_input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    EXPECT_FALSE(e.diagnostics().empty());
    if (!e.diagnostics().empty()) return e.diagnostics().items().front();
    return {};
  }
  ADD_FAILURE() << "expected an InputError";
  return {};
}

// The same error: code, message, file and byte offset.
inline void expect_same_diagnostic(const Diagnostic& got, const Diagnostic& want) {
  EXPECT_EQ(got.code, want.code);
  EXPECT_EQ(got.message, want.message);
  EXPECT_EQ(got.span.file, want.span.file);
  EXPECT_EQ(got.span.byte_offset, want.span.byte_offset);
}

}  // namespace mountscreen::io::test
