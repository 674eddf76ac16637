// A small synthetic dataset for the discovery tests, written as CSV: `id`, quantities
// a..d, a constant, a twin of `a` (equal up to rounding) and the metric VDV, which
// depends on a line in the (a, b) plane plus noise.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/files.hpp"

namespace mountscreen::fixtures {

struct SmallData {
  std::vector<std::vector<double>> cols;  // a, b, c, d, flat, a_twin, VDV
  std::vector<std::string> names = {"a", "b", "c", "d", "flat", "a_twin", "VDV"};
  std::string path;
};

inline SmallData small_data(const std::string& dir, std::size_t rows, unsigned seed) {
  SmallData s;
  s.cols.assign(7, std::vector<double>(rows));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  for (std::size_t i = 0; i < rows; ++i) {
    const double a = z(rng), b = 3.0 * z(rng) + 10.0, c = z(rng), d = z(rng);
    s.cols[0][i] = a;
    s.cols[1][i] = b;
    s.cols[2][i] = c;
    s.cols[3][i] = d;
    s.cols[4][i] = 7.0;
    s.cols[5][i] = a * (1.0 + 1e-15);
    s.cols[6][i] = 100.0 + 10.0 * a - 2.0 * (b - 10.0) + 2.0 * c + 6.0 * z(rng);
  }
  std::ostringstream csv;
  csv.precision(17);
  csv << "id";
  for (const auto& n : s.names) csv << "," << n;
  csv << "\n";
  for (std::size_t i = 0; i < rows; ++i) {
    csv << i;
    for (const auto& c : s.cols) csv << "," << c[i];
    csv << "\n";
  }
  s.path = write_text(dir, "small.csv", csv.str());
  return s;
}

// A test with a fresh temporary directory, removed with the test object.
class DiscoverTest : public ::testing::Test {
 protected:
  const TempDir tmp{"discover-test"};
  const std::filesystem::path& dir = tmp.path();
};

}  // namespace mountscreen::fixtures
