#include "engine/io/parquet/thrift.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <optional>
#include <random>

#include "engine/diag/diagnostic.hpp"
#include "tests/engine/io/io_test_support.hpp"

namespace mountscreen::io::parquet {
namespace {

std::span<const std::uint8_t> bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Thrift, KnownEncodings) {
  // From the compact protocol spec: field 1 (delta 1) of type i32 is 0x15; ZigZag(-1)=1,
  // ZigZag(1)=2; field ids jumping by more than 15 use the long form.
  CompactWriter w;
  w.struct_begin();
  w.field_i32(1, -1);
  w.field_i32(2, 1);
  w.field_i64(40, 300);
  w.field_bool(41, true);
  w.struct_end();
  EXPECT_EQ(w.bytes(), std::string("\x15\x01\x15\x02\x06\x50\xd8\x04\x11\x00", 10));
}

TEST(Thrift, RoundTrip) {
  CompactWriter w;
  w.struct_begin();
  w.field_i64(3, std::numeric_limits<std::int64_t>::min());
  w.field_binary(4, "héllo");
  w.field(5, CType::list);
  w.list_header(CType::i32, 20);
  for (int i = 0; i < 20; ++i) w.write_i32(i * 1000 - 5);
  w.field(6, CType::structure);
  w.struct_begin();
  w.field_bool(1, false);
  w.struct_end();
  w.field_i32(7, 42);
  w.struct_end();
  const std::string b = w.bytes();
  CompactReader r(bytes(b), "f", 100, "test");
  r.struct_begin();
  FieldHeader h;
  ASSERT_TRUE(r.next_field(h));
  EXPECT_EQ(h.id, 3);
  EXPECT_EQ(r.read_i64(), std::numeric_limits<std::int64_t>::min());
  ASSERT_TRUE(r.next_field(h));
  EXPECT_EQ(r.read_binary(), "héllo");
  ASSERT_TRUE(r.next_field(h));
  const ListHeader l = r.read_list_header();
  EXPECT_EQ(l.size, 20u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(r.read_i32(), i * 1000 - 5);
  ASSERT_TRUE(r.next_field(h));
  r.skip(h.type);  // skipping a nested struct keeps field ids of the outer struct right
  ASSERT_TRUE(r.next_field(h));
  EXPECT_EQ(h.id, 7);
  EXPECT_EQ(r.read_i32(), 42);
  EXPECT_FALSE(r.next_field(h));
  EXPECT_EQ(r.position(), b.size());
}

TEST(Thrift, CorruptInputFailsWithOffset) {
  const std::string truncated(
      "\x18\x10"
      "ab",
      4);  // binary field claiming 16 bytes
  CompactReader r(bytes(truncated), "f.parquet", 1000, "footer");
  r.struct_begin();
  FieldHeader h;
  ASSERT_TRUE(r.next_field(h));
  const Diagnostic d = test::expect_input_error([&] { (void)r.read_binary(); });
  EXPECT_EQ(d.code, "parquet-corrupt-thrift");
  EXPECT_EQ(d.span.file, "f.parquet");
  EXPECT_EQ(d.span.byte_offset, 1002u);

  const std::string long_varint(12, '\xff');
  CompactReader v(bytes(long_varint), "f", 0, "x");
  EXPECT_EQ(test::expect_input_error([&] { (void)v.read_i64(); }).code, "parquet-corrupt-thrift");

  // Deeply nested structs are refused, not recursed into.
  const std::string deep(1000, '\x1c');
  CompactReader n(bytes(deep), "f", 0, "x");
  EXPECT_EQ(test::expect_input_error([&] { n.skip(CType::structure); }).code,
            "parquet-corrupt-thrift");

  // A list claiming more elements than there are bytes.
  const std::string list("\xf5\xff\xff\xff\x0f", 5);
  CompactReader li(bytes(list), "f", 0, "x");
  EXPECT_EQ(test::expect_input_error([&] { (void)li.read_list_header(); }).code,
            "parquet-corrupt-thrift");
}

// ---- the quick skip (thrift.cpp) against the general path ----
// A reader with 25 structs open may not take the quick skip (it could run the general
// path out of depth), so the same bytes skipped by it and by a fresh reader compare
// the two: they must accept the same bytes, end at the same byte and raise the same
// errors at the same offsets.

struct Outcome {
  bool ok = false;
  std::size_t position = 0;
  bool noted = false;  // skip_struct_noting's answer
  std::string message;
  std::optional<std::uint64_t> offset;
  bool operator==(const Outcome&) const = default;
};

std::ostream& operator<<(std::ostream& os, const Outcome& o) {
  return os << (o.ok ? "ok at " + std::to_string(o.position) + (o.noted ? " (noted)" : "")
                     : o.message + " at " + std::to_string(o.offset.value_or(0)));
}

constexpr int kOpenForGeneral = 25;

Outcome skip_struct(const std::string& b, bool general, bool noting) {
  CompactReader r(bytes(b), "f", 7, "test");
  for (int i = 0; i < (general ? kOpenForGeneral : 0); ++i) r.struct_begin();
  Outcome o;
  try {
    if (noting) {
      o.noted = r.skip_struct_noting(3);
    } else {
      r.skip(CType::structure);
    }
    o.ok = true;
    o.position = r.position();
  } catch (const InputError& e) {
    const Diagnostic& d = e.diagnostics().items().front();
    o.message = d.message;
    o.offset = d.span.byte_offset;
  }
  return o;
}

// A random struct body (fields through STOP) of every wire type, nested up to `depth`,
// with short and long field headers, varints of every length and lists both short and
// long.
void random_struct(std::mt19937& rng, CompactWriter& w, int depth);

void random_value(std::mt19937& rng, CompactWriter& w, CType t, int depth) {
  const auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
  switch (t) {
    case CType::i8:
      w.write_i8(static_cast<std::int8_t>(rng()));
      break;
    case CType::i16:
    case CType::i32:
    case CType::i64:
      w.write_i64(
          static_cast<std::int64_t>((static_cast<std::uint64_t>(rng()) << 32 | rng()) >> pick(64)));
      break;
    case CType::dbl:
      w.write_raw(std::string(8, static_cast<char>(rng())));
      break;
    case CType::binary:
      w.write_binary(std::string(static_cast<std::size_t>(pick(4) == 0 ? 150 : pick(12)), 'x'));
      break;
    case CType::list:
    case CType::set: {
      const CType e = static_cast<CType>(1 + pick(depth > 0 ? 12 : 8));
      const auto n = static_cast<std::uint32_t>(pick(3) == 0 ? 15 + pick(10) : pick(5));
      w.list_header(e, n);
      for (std::uint32_t i = 0; i < n; ++i) {
        if (e == CType::bool_true || e == CType::bool_false) {
          w.write_i8(1);
        } else {
          random_value(rng, w, e, depth - 1);
        }
      }
      break;
    }
    case CType::map:  // (the quick skip leaves maps to the general path)
      if (pick(2) == 0) {
        w.write_i8(0);  // empty: its size only
        break;
      }
      w.write_i8(2);
      w.write_i8(0x58);  // i32 keys, binary values
      for (int i = 0; i < 2; ++i) {
        w.write_i32(static_cast<std::int32_t>(rng()));
        w.write_binary("ab");
      }
      break;
    case CType::structure:
      random_struct(rng, w, depth - 1);
      break;
    default:
      break;
  }
}

void random_struct(std::mt19937& rng, CompactWriter& w, int depth) {
  w.struct_begin();
  std::int16_t id = 0;
  const int fields = static_cast<int>(rng() % 8);
  for (int f = 0; f < fields; ++f) {
    id = static_cast<std::int16_t>(id + (rng() % 5 == 0 ? 20 + rng() % 50 : 1 + rng() % 3));
    const auto t = static_cast<CType>(1 + rng() % (depth > 0 ? 12 : 8));
    if (t == CType::bool_true || t == CType::bool_false) {
      w.field_bool(id, rng() % 2 == 0);
      continue;
    }
    w.field(id, t);
    random_value(rng, w, t, depth);
  }
  w.struct_end();
}

std::vector<std::string> skip_samples() {
  std::vector<std::string> valid;
  std::mt19937 rng(2024);
  for (int i = 0; i < 300; ++i) {
    CompactWriter w;
    random_struct(rng, w, 4);
    valid.push_back(w.take());
  }
  // Decreasing ids (the long header form).
  valid.push_back(std::string("\x35\x02\x05\x02\x04\x00", 6));
  // Real footers.
  const std::string dir = std::string(MOUNTSCREEN_TEST_DATA_DIR) + "/parquet";
  for (const char* name : {"flat_zstd.parquet", "flat_rowgroups.parquet", "mc_like_small.parquet",
                           "hyparquet_v2_multipage.parquet", "logical_types.parquet"}) {
    const std::string f = test::read_file(dir + "/" + name);
    std::uint32_t len;
    std::memcpy(&len, f.data() + f.size() - 8, 4);
    valid.push_back(f.substr(f.size() - 8 - len, len));
  }
  std::vector<std::string> out;
  for (const std::string& v : valid) {
    out.push_back(v);
    out.push_back(v + std::string(40, '\0'));  // bytes after the struct: quick to its end
    for (int k = 0; k < 6; ++k) {
      const std::size_t cut = rng() % (v.size() + 1);
      out.push_back(v.substr(0, cut));
      std::string flipped = v + std::string(rng() % 2 == 0 ? 0 : 40, '\0');
      for (int n = 0; n < 1 + static_cast<int>(rng() % 3); ++n) {
        flipped[rng() % v.size()] = static_cast<char>(rng());
      }
      out.push_back(flipped);
    }
  }
  return out;
}

TEST(Thrift, QuickSkipAgreesWithTheGeneralPath) {
  std::size_t compared = 0, quick_ok = 0;
  for (const std::string& b : skip_samples()) {
    for (const bool noting : {false, true}) {
      const Outcome general = skip_struct(b, true, noting);
      // The general reader has less depth left: where that alone made it fail, there
      // is nothing to compare.
      if (!general.ok && general.message.find("nested too deeply") != std::string::npos) continue;
      const Outcome quick = skip_struct(b, false, noting);
      ASSERT_EQ(quick, general) << ::testing::PrintToString(b);
      ++compared;
      quick_ok += quick.ok ? 1 : 0;
    }
  }
  EXPECT_GT(compared, 7000u);
  EXPECT_GT(quick_ok, 1500u);  // both outcomes are well represented
  EXPECT_LT(quick_ok, compared - 1500);
}

}  // namespace
}  // namespace mountscreen::io::parquet
