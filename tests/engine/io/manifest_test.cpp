#include "engine/io/manifest.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/diag/diagnostic.hpp"
#include "tests/support/files.hpp"

namespace mountscreen::io {
namespace {

Manifest two_parts() {
  Manifest m;
  m.begin = 10;
  m.end = 30;
  m.provenance = {{"seed", "3"}, {"setup", "a \"quoted\"\nline"}};
  m.parts = {{"part-00000.parquet", 10, 25, 5, "00000001"},
             {"part-00001.parquet", 25, 30, 3, "00000002"}};
  return m;
}

std::string code_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.diagnostics().items().front().code;
  }
  return "none";
}

TEST(Manifest, PartNamesSortInPartOrderUpTo99999) {
  EXPECT_EQ(part_file_name(0), "part-00000.parquet");
  EXPECT_EQ(part_file_name(42), "part-00042.parquet");
  EXPECT_EQ(part_file_name(123456), "part-123456.parquet");
  EXPECT_LT(part_file_name(9999), part_file_name(10000));
}

TEST(Manifest, JsonRoundTrip) {
  const Manifest m = two_parts();
  const Manifest back = parse_manifest(manifest_json(m), "m.json");
  EXPECT_EQ(back.begin, 10u);
  EXPECT_EQ(back.end, 30u);
  EXPECT_EQ(back.provenance, m.provenance);
  ASSERT_EQ(back.parts.size(), 2u);
  EXPECT_EQ(back.parts[1].file, "part-00001.parquet");
  EXPECT_EQ(back.parts[1].begin, 25u);
  EXPECT_EQ(back.parts[1].end, 30u);
  EXPECT_EQ(back.parts[1].bytes, 3u);
  EXPECT_EQ(back.parts[1].crc32, "00000002");
}

TEST(Manifest, PartsThatDoNotFollowEachOtherAreRefused) {
  Manifest gap = two_parts();
  gap.parts[1].begin = 26;
  EXPECT_EQ(code_of([&] { parse_manifest(manifest_json(gap), "m.json"); }), "dataset-bad-manifest");
  Manifest short_total = two_parts();
  short_total.end = 31;
  EXPECT_EQ(code_of([&] { parse_manifest(manifest_json(short_total), "m.json"); }),
            "dataset-bad-manifest");
  Manifest escapes = two_parts();
  escapes.parts[0].file = "../part-00000.parquet";
  EXPECT_EQ(code_of([&] { parse_manifest(manifest_json(escapes), "m.json"); }),
            "dataset-bad-manifest");
  EXPECT_EQ(code_of([&] { parse_manifest("{\"format\": ", "m.json"); }), "dataset-bad-manifest");
  EXPECT_EQ(code_of([&] { parse_manifest("{\"format\": \"mountscreen-parts\"}", "m.json"); }),
            "dataset-bad-manifest");
}

TEST(Manifest, Crc32OfTheStandardCheckString) {
  // The CRC-32 (ISO-HDLC) check value of "123456789" is 0xCBF43926.
  const fixtures::TempDir tmp("manifest");
  const std::string path = fixtures::write_text(tmp.path().string(), "check", "123456789");
  const auto [crc, bytes] = file_crc32(path);
  EXPECT_EQ(crc, "cbf43926");
  EXPECT_EQ(bytes, 9u);
}

TEST(Manifest, CheckPartsNamesTheFirstPartThatDoesNotMatch) {
  const fixtures::TempDir tmp("manifest");
  const std::string dir = tmp.path().string();
  const std::string a = fixtures::write_text(dir, "part-00000.parquet", "12345");
  const std::string b = fixtures::write_text(dir, "part-00001.parquet", "123");
  const Manifest m = two_parts();
  std::vector<std::string> found{a, b};
  EXPECT_EQ(check_parts(dir, m, found), found);

  EXPECT_EQ(code_of([&] { check_parts(dir, m, std::vector<std::string>{a}); }),
            "dataset-part-missing");
  fixtures::write_text(dir, "part-00001.parquet", "12");
  EXPECT_EQ(code_of([&] { check_parts(dir, m, found); }), "dataset-part-truncated");
  fixtures::write_text(dir, "part-00001.parquet", "1234");
  EXPECT_EQ(code_of([&] { check_parts(dir, m, found); }), "dataset-part-changed");
  fixtures::write_text(dir, "part-00001.parquet", "123");
  const std::string extra = fixtures::write_text(dir, "part-00002.parquet", "x");
  EXPECT_EQ(code_of([&] {
              check_parts(dir, m, std::vector<std::string>{a, b, extra});
            }),
            "dataset-part-unlisted");
  try {
    check_parts(dir, m, std::vector<std::string>{a, b, extra});
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostics().items().front().span.file, extra);
    EXPECT_NE(e.diagnostics().items().front().message.find("part-00002.parquet"),
              std::string::npos);
  }
}

TEST(Manifest, VerifyChecksumsNamesAPartWhoseBytesChanged) {
  const fixtures::TempDir tmp("manifest");
  const std::string dir = tmp.path().string();
  fixtures::write_text(dir, "part-00000.parquet", "12345");
  fixtures::write_text(dir, "part-00001.parquet", "123");
  Manifest m = two_parts();
  m.parts[0].crc32 = "cbf53a1c";  // zlib.crc32(b"12345"), by Python
  m.parts[1].crc32 = "884863d2";  // zlib.crc32(b"123")
  verify_checksums(dir, m);
  fixtures::write_text(dir, "part-00000.parquet", "12346");  // same size, another byte
  EXPECT_EQ(code_of([&] { verify_checksums(dir, m); }), "dataset-part-changed");
}

TEST(Manifest, ReadManifestOfADirectoryWithoutOneIsNone) {
  const fixtures::TempDir tmp("manifest");
  EXPECT_FALSE(read_manifest(tmp.path().string()).has_value());
  write_manifest(tmp.path().string(), two_parts());
  const std::optional<Manifest> m = read_manifest(tmp.path().string());
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->parts.size(), 2u);
}

}  // namespace
}  // namespace mountscreen::io
