#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/run.hpp"

namespace mountscreen {
namespace {

namespace fs = std::filesystem;
using fixtures::run_screen;

TEST(SuggestCommand, WhatItPrintsForTheWinnerIsWhatCompareOfTheWrittenFilePrints) {
  const fixtures::TempDir tmp("suggest-cli");
  const std::filesystem::path& dir = tmp.path();
  const std::string src = MOUNTSCREEN_SOURCE_DIR;
  const std::string data = (dir / "d.parquet").string();
  ASSERT_EQ(run_screen({"generate", src + "/datasets/nominal.toml", "-n", "3000", "-q", "-o", data})
                .exit_code,
            0);
  const std::string bench = src + "/rules/benchmark.req";
  const std::string out = (dir / "suggested.req").string();
  const auto s =
      run_screen({"suggest", data, "--match-included", bench, "--top", "8", "--bootstrap", "20",
                  "-o", out, "--report", (dir / "r.html").string()});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto c = run_screen({"compare", bench, out, data, "--limit-from", bench});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  ASSERT_GE(s.out.size(), c.out.size());
  EXPECT_EQ(s.out.substr(s.out.size() - c.out.size()), c.out);
  // The file is in the shipped style: q the additive offset, tunable by `screen tune`.
  const std::string text = fixtures::read_file(out);
  EXPECT_NE(text.find("\nmetric VDV\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nparam m = "), std::string::npos) << text;
  EXPECT_NE(text.find("\nparam q = "), std::string::npos) << text;
  EXPECT_NE(text.find(" m * "), std::string::npos) << text;
  EXPECT_NE(text.find(" + q\n"), std::string::npos) << text;
  const auto t = run_screen(
      {"tune", out, data, "--param", "q", "--match-included", bench, "--format", "json"});
  EXPECT_EQ(t.exit_code, 0) << t.err;
  // The report has the ranking and the two histograms.
  const std::string html = fixtures::read_file(dir / "r.html");
  EXPECT_NE(html.find("id=\"ranking\""), std::string::npos);
  EXPECT_NE(html.find("\"ranking\":"), std::string::npos);
  // JSON: the candidates and the winner on each part.
  const auto j = run_screen({"suggest", data, "--match-included", bench, "--top", "6",
                             "--bootstrap", "0", "--format", "json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const auto js = nlohmann::json::parse(j.out);
  EXPECT_FALSE(js["candidates"].empty());
  for (const char* part : {"search", "check", "whole"}) EXPECT_TRUE(js["winner"].contains(part)) << part;
  EXPECT_EQ(js["winner"]["whole"]["n_included"], js["winner"]["whole"]["reference"]["n_included"]);
  // The shipped rules/suggested.req keeps binding to what `screen generate` writes.
  const auto shipped = run_screen({"compare", bench, src + "/rules/suggested.req", data,
                                   "--limit-from", bench, "--format", "json"});
  EXPECT_EQ(shipped.exit_code, 0) << shipped.err;
}

TEST(SuggestCommand, BadOptionsAreExitTwo) {
  const fixtures::TempDir tmp("suggest-cli-bad");
  const std::filesystem::path& dir = tmp.path();
  const std::string csv = fixtures::write_text(dir.string(), "d.csv", "id,a,b,VDV\n0,1,2,3\n1,2,1,2\n2,3,5,1\n3,4,4,4\n");
  auto r = run_screen({"suggest", csv, "--included", "2", "--holdout", "1.5"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error[discover-bad-option]"), std::string::npos) << r.err;
  r = run_screen({"suggest", csv, "--included", "9"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error[discover-inclusion]"), std::string::npos) << r.err;
  r = run_screen({"suggest", csv, "--included", "2", "--objective", "limit"});
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace mountscreen
