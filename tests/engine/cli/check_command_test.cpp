#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/run.hpp"

namespace mountscreen {
namespace {

TEST(CheckCommand, CountsTakeTheNumberTheyNeed) {
  const fixtures::TempDir tmp("check-cli");
  const std::filesystem::path& dir = tmp.path();
  const auto one = fixtures::write_text(dir.string(), "one.req", "require a: VDV < 1\n");
  const auto r1 = fixtures::run_screen({"check", one});
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  EXPECT_NE(r1.out.find("syntax ok, 1 statement, 1 requirement ("), std::string::npos) << r1.out;
  const auto two = fixtures::write_text(dir.string(), "two.req", "param p = 1\nrequire a: VDV < p\nrequire b: VDV > 0\n");
  const auto r2 = fixtures::run_screen({"check", two});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_NE(r2.out.find("syntax ok, 3 statements, 2 requirements ("), std::string::npos) << r2.out;
}

}  // namespace
}  // namespace mountscreen
