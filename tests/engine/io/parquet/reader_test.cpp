// The reader against files written by other programs (DuckDB, hyparquet-writer):
// every fixture must reproduce DuckDB's summary and, value by value, the row dumps
// that DuckDB and hyparquet agree on. Then projection, part directories, statistics
// and bad input.
#include "engine/exec/executor.hpp"
#include "engine/io/parquet/reader.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "engine/io/parquet/metadata.hpp"
#include "engine/io/parquet/thrift.hpp"
#include "engine/io/summary.hpp"
#include "tests/engine/io/io_test_support.hpp"

namespace mountscreen::io::parquet {
namespace {

using test::fixture;

struct FixtureCase {
  std::string name;
  std::string rows_file;
  std::size_t rows_lines = 0;
};

void PrintTo(const FixtureCase& c, std::ostream* os) { *os << c.name; }

std::vector<FixtureCase> manifest() {
  const auto m = nlohmann::json::parse(test::read_file(fixture("MANIFEST.json")));
  std::vector<FixtureCase> out;
  for (const auto& f : m["fixtures"]) {
    FixtureCase c;
    c.name = f["name"].get<std::string>();
    if (f.contains("rows_file") && f["rows_file"].is_string()) {
      c.rows_file = f["rows_file"].get<std::string>();
      c.rows_lines = f["rows_lines"].get<std::size_t>();
    }
    out.push_back(c);
  }
  // Written for this project by DuckDB 1.5.6 (see tests/data/parquet/EXTRA.md).
  out.push_back({"int_annotations", "int_annotations.rows.jsonl", 3000});
  out.push_back({"logical_types", "logical_types.rows.jsonl", 2500});
  // Built by hand (reader_conformance_test.cpp); summaries and rows as DuckDB reads them.
  out.push_back({"bool_rle", "bool_rle.rows.jsonl", 104});
  out.push_back({"v2_empty_values", "v2_empty_values.rows.jsonl", 1});
  out.push_back({"column_chunk_kv", "column_chunk_kv.rows.jsonl", 3});
  return out;
}

class Fixture : public ::testing::TestWithParam<FixtureCase> {};

TEST_P(Fixture, SummaryMatchesDuckDB) {
  const FixtureCase& c = GetParam();
  const auto reader = ParquetReader::open(fixture(c.name + ".parquet"));
  const auto got = nlohmann::json::parse(to_json(summarize(reader)));
  std::vector<std::string> diffs;
  test::diff_json(got, test::expected_summary(c.name), "", diffs);
  EXPECT_TRUE(diffs.empty()) << c.name << ":\n" << ::testing::PrintToString(diffs);
}

// Compares one row dump value (DuckDB/hyparquet conventions) with a cell we read.
void expect_cell(const Column& col, std::size_t row, const nlohmann::json& want,
                 const std::string& where) {
  if (want.is_null()) {
    EXPECT_FALSE(col.is_valid(row)) << where << " should be NULL";
    return;
  }
  ASSERT_TRUE(col.is_valid(row)) << where << " is NULL, want " << want.dump();
  if (want == "(unsupported type)") return;  // e.g. DATE: the dump shows presence only
  const bool is_unsigned = col.descriptor.converted == ConvertedType::uint_32 ||
                           col.descriptor.converted == ConvertedType::uint_64;
  const auto as_double = [&](double v) {
    if (want.is_string()) {
      const std::string s = want.get<std::string>();
      if (s == "NaN") {
        EXPECT_TRUE(std::isnan(v)) << where;
      } else {
        EXPECT_EQ(v, s == "Infinity" ? INFINITY : -INFINITY) << where;
      }
      return;
    }
    const double w = want.get<double>();
    EXPECT_EQ(v, w) << where;
    EXPECT_EQ(std::signbit(v), std::signbit(w)) << where << " (sign of zero)";
  };
  switch (col.descriptor.value_type) {
    case ValueType::float64:
      as_double(col.as<double>()[row]);
      break;
    case ValueType::float32:
      as_double(static_cast<double>(col.as<float>()[row]));
      break;
    case ValueType::int32: {
      const std::int32_t v = col.as<std::int32_t>()[row];
      EXPECT_EQ(is_unsigned ? std::to_string(static_cast<std::uint32_t>(v)) : std::to_string(v),
                want.get<std::string>())
          << where;
      break;
    }
    case ValueType::int64: {
      const std::int64_t v = col.as<std::int64_t>()[row];
      EXPECT_EQ(is_unsigned ? std::to_string(static_cast<std::uint64_t>(v)) : std::to_string(v),
                want.get<std::string>())
          << where;
      break;
    }
    case ValueType::boolean:
      EXPECT_EQ(col.as<std::uint8_t>()[row] != 0, want.get<bool>()) << where;
      break;
    case ValueType::string:
      EXPECT_EQ(col.strings()[row], want.get<std::string>()) << where;
      break;
    case ValueType::unsupported:
      break;
  }
}

TEST_P(Fixture, RowsMatchDump) {
  const FixtureCase& c = GetParam();
  if (c.rows_file.empty()) GTEST_SKIP() << "no row dump for " << c.name;
  const auto reader = ParquetReader::open(fixture(c.name + ".parquet"));
  std::istringstream lines(test::read_file(fixture(c.rows_file)));
  std::string line;
  std::size_t row = 0;
  for (std::size_t g = 0; g < reader.num_row_groups() && row < c.rows_lines; ++g) {
    const Table t = reader.read_row_group(g);
    ASSERT_EQ(t.columns.size(), reader.schema().size());
    for (std::size_t r = 0; r < t.num_rows && row < c.rows_lines; ++r, ++row) {
      ASSERT_TRUE(std::getline(lines, line)) << "dump ends at row " << row;
      const auto want = nlohmann::json::parse(line);
      ASSERT_EQ(want.size(), t.columns.size());
      for (const Column& col : t.columns) {
        expect_cell(col, r, want.at(col.descriptor.name),
                    c.name + " row " + std::to_string(row) + " column " + col.descriptor.name);
      }
      if (HasFailure()) return;
    }
  }
  EXPECT_EQ(row, c.rows_lines);
}

INSTANTIATE_TEST_SUITE_P(Fixtures, Fixture, ::testing::ValuesIn(manifest()),
                         [](const auto& p) { return p.param.name; });

TEST(ParquetReader, ProjectionReadsOnlyTheAskedChunks) {
  // Overwrite the bytes of c_text's column chunk with garbage: columns that are not
  // asked for must not be touched, so reading the others still works.
  const std::string src = fixture("flat_uncompressed.parquet");
  const auto reader = ParquetReader::open(src);
  const std::size_t text = *reader.column_index("c_text");
  const std::size_t dbl = *reader.column_index("c_double");
  std::string bytes = test::read_file(src);
  // Locate c_text's chunk through our own footer parse.
  std::uint32_t footer_len;
  std::memcpy(&footer_len, bytes.data() + bytes.size() - 8, 4);
  const auto* footer =
      reinterpret_cast<const std::uint8_t*>(bytes.data() + bytes.size() - 8 - footer_len);
  CompactReader r(std::span<const std::uint8_t>(footer, footer_len), "x", 0, "footer");
  const FileMetaData m = read_file_metadata(r);
  const ColumnMetaData& cm = *m.row_groups[0].columns[text].meta_data;
  const std::int64_t start = cm.dictionary_page_offset.value_or(cm.data_page_offset);
  std::memset(bytes.data() + start, 0xAB, static_cast<std::size_t>(cm.total_compressed_size));
  fixtures::TempDir dir("io");
  const std::string bad = dir.file("bad.parquet");
  test::write_file(bad, bytes);

  const auto damaged = ParquetReader::open(bad);
  const std::vector<std::size_t> just_double{dbl};
  const Table t = damaged.read_row_group(0, just_double);
  ASSERT_EQ(t.columns.size(), 1u);
  EXPECT_EQ(t.columns[0].descriptor.name, "c_double");
  const Table ref = reader.read_row_group(0, just_double);
  EXPECT_EQ(t.columns[0].as<double>().size(), ref.columns[0].as<double>().size());
  const std::vector<std::size_t> just_text{text};
  const Diagnostic d =
      test::expect_input_error([&] { (void)damaged.read_row_group(0, just_text); });
  EXPECT_TRUE(d.code.starts_with("parquet-")) << d.code;
  EXPECT_EQ(d.span.file, bad);
  ASSERT_TRUE(d.span.byte_offset.has_value());
  EXPECT_GE(*d.span.byte_offset, static_cast<std::uint64_t>(start));
}

TEST(ParquetReader, ProjectionKeepsTheRequestedOrder) {
  const auto reader = ParquetReader::open(fixture("flat_zstd.parquet"));
  const std::vector<std::string> names{"c_bool", "c_double"};
  const Table t = reader.read_row_group(0, reader.resolve(names));
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.columns[0].descriptor.name, "c_bool");
  EXPECT_EQ(t.columns[1].descriptor.name, "c_double");
  EXPECT_EQ(t.num_rows, 5000u);
}

TEST(ParquetReader, UnknownColumnSuggestsAName) {
  const auto reader = ParquetReader::open(fixture("flat_zstd.parquet"));
  const std::vector<std::string> names{"c_dubble"};
  const Diagnostic d = test::expect_input_error([&] { (void)reader.resolve(names); });
  EXPECT_EQ(d.code, "parquet-unknown-column");
  EXPECT_NE(d.hint.find("c_double"), std::string::npos);
}

TEST(ParquetReader, NullDoubleIsNaNWithValidityZero) {
  const auto reader = ParquetReader::open(fixture("nulls.parquet"));
  const std::vector<std::string> names{"all_null_double"};
  const Table t = reader.read_row_group(0, reader.resolve(names));
  const Column& c = t.columns[0];
  ASSERT_EQ(c.validity.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_TRUE(std::isnan(c.as<double>()[i]));
    EXPECT_EQ(c.validity[i], 0);
  }
}

TEST(ParquetReader, DirectoryOfPartsReadsAsOneTable) {
  fixtures::TempDir dir("io");
  // Name order, not creation order: b is written first but read second.
  std::filesystem::copy_file(fixture("one_row.parquet"), dir.file("part-b.parquet"));
  std::filesystem::copy_file(fixture("flat_rowgroups.parquet"), dir.file("part-a.parquet"));
  test::write_file(dir.file("_SUCCESS"), "");
  // flat_rowgroups and one_row have different schemas: refused, naming the part.
  const Diagnostic d = test::expect_input_error([&] { (void)ParquetReader::open(dir.path()); });
  EXPECT_EQ(d.code, "parquet-schema-mismatch");
  EXPECT_EQ(d.span.file, dir.file("part-b.parquet"));

  std::filesystem::remove(dir.file("part-b.parquet"));
  std::filesystem::copy_file(fixture("flat_rowgroups.parquet"), dir.file("part-b.parquet"));
  const auto reader = ParquetReader::open(dir.path());
  const auto single = ParquetReader::open(fixture("flat_rowgroups.parquet"));
  EXPECT_EQ(reader.num_rows(), 2 * single.num_rows());
  EXPECT_EQ(reader.num_row_groups(), 2 * single.num_row_groups());
  ASSERT_EQ(reader.files().size(), 2u);
  EXPECT_EQ(reader.files()[0], dir.file("part-a.parquet"));
  const std::size_t last = reader.num_row_groups() - 1;
  const Table a = reader.read_row_group(last);
  const Table b = single.read_row_group(single.num_row_groups() - 1);
  EXPECT_EQ(a.columns[0].as<double>().size(), b.columns[0].as<double>().size());
  EXPECT_EQ(a.columns[5].strings(), b.columns[5].strings());

  fixtures::TempDir empty("io");
  EXPECT_EQ(test::expect_input_error([&] { (void)ParquetReader::open(empty.path()); }).code,
            "parquet-empty-directory");
}

TEST(ParquetReader, ChunkStatisticsBoundTheValues) {
  // Identity: the footer's min/max/null count must agree with the values themselves.
  const auto reader = ParquetReader::open(fixture("flat_rowgroups.parquet"));
  const std::size_t c = *reader.column_index("c_int64");
  for (std::size_t g = 0; g < reader.num_row_groups(); ++g) {
    const ChunkStatistics& s = reader.chunk(g, c).statistics;
    const std::vector<std::size_t> cols{c};
    const Table t = reader.read_row_group(g, cols);
    const Column& col = t.columns[0];
    std::int64_t lo = std::numeric_limits<std::int64_t>::max(),
                 hi = std::numeric_limits<std::int64_t>::min();
    for (std::size_t i = 0; i < col.size(); ++i) {
      if (!col.is_valid(i)) continue;
      lo = std::min(lo, col.as<std::int64_t>()[i]);
      hi = std::max(hi, col.as<std::int64_t>()[i]);
    }
    ASSERT_TRUE(s.null_count.has_value());
    EXPECT_EQ(static_cast<std::size_t>(*s.null_count), col.null_count());
    ASSERT_TRUE(std::holds_alternative<std::int64_t>(s.min));
    EXPECT_EQ(std::get<std::int64_t>(s.min), lo);
    EXPECT_EQ(std::get<std::int64_t>(s.max), hi);
  }
  const ChunkInfo& info = reader.chunk(0, *reader.column_index("c_varchar"));
  EXPECT_FALSE(info.codec.empty());
  EXPECT_FALSE(info.encodings.empty());
}

TEST(ParquetReader, ThreadsAndBatchingDoNotChangeWhatIsRead) {
  const std::string file = fixture("flat_rowgroups.parquet");
  const auto serial = ParquetReader::open(file);
  ReaderOptions o;
  exec::Executor o_executor(3);
  o.executor = &o_executor;
  const auto parallel = ParquetReader::open(file, o);
  std::vector<std::size_t> cols(serial.schema().size());
  for (std::size_t i = 0; i < cols.size(); ++i) cols[i] = cols.size() - 1 - i;  // any order
  std::vector<Table> batch;
  Table reused;
  for (std::size_t first = 0; first < serial.num_row_groups(); first += 2) {
    const std::size_t n = std::min<std::size_t>(2, serial.num_row_groups() - first);
    parallel.read_row_groups(first, n, cols, batch);  // reuses batch's storage
    ASSERT_EQ(batch.size(), n);
    for (std::size_t k = 0; k < n; ++k) {
      serial.read_row_group(first + k, cols, reused);  // reuses `reused`
      ASSERT_EQ(batch[k].num_rows, reused.num_rows);
      for (std::size_t c = 0; c < cols.size(); ++c) {
        const Column& a = batch[k].columns[c];
        const Column& b = reused.columns[c];
        EXPECT_EQ(a.descriptor, b.descriptor);
        EXPECT_EQ(a.validity, b.validity);
        if (a.descriptor.value_type == ValueType::float64) {
          for (std::size_t i = 0; i < a.size(); ++i) {
            EXPECT_TRUE(a.as<double>()[i] == b.as<double>()[i] ||
                        (std::isnan(a.as<double>()[i]) && std::isnan(b.as<double>()[i])));
          }
        } else if (a.descriptor.value_type == ValueType::string) {
          EXPECT_EQ(a.strings(), b.strings());
        } else if (a.descriptor.value_type == ValueType::int64) {
          EXPECT_EQ(a.as<std::int64_t>(), b.as<std::int64_t>());
        }
      }
    }
  }
  const std::vector<std::string> bad{"c_double"};
  EXPECT_THROW(parallel.read_row_groups(4, 2, parallel.resolve(bad), batch), std::out_of_range);
}

TEST(ParquetReader, ConcurrentFirstUseOfChunksAgreesWithSerialUse) {
  // The footer's column chunks are parsed on first use (footer.hpp): threads asking for
  // the same chunks of a fresh reader at once, each in an order of its own, must see
  // what one thread sees. (Run under the asan preset too.)
  const std::string file = fixture("flat_rowgroups.parquet");
  const auto serial = ParquetReader::open(file);
  const auto shared = ParquetReader::open(file);
  const std::size_t groups = serial.num_row_groups(), columns = serial.schema().size();
  ASSERT_GT(groups, 1u);
  constexpr unsigned kThreads = 4;
  shared.reserve_workers(kThreads);
  std::vector<std::vector<Column>> got(kThreads, std::vector<Column>(groups * columns));
  std::vector<std::vector<std::optional<std::int64_t>>> nulls(
      kThreads, std::vector<std::optional<std::int64_t>>(groups * columns));
  {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < kThreads; ++t) {
      pool.emplace_back([&, t] {
        std::vector<std::size_t> order(groups * columns);
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        std::shuffle(order.begin(), order.end(), std::mt19937(t));
        for (std::size_t i : order) {
          const std::size_t g = i / columns, c = i % columns;
          nulls[t][i] = shared.chunk(g, c).statistics.null_count;
          if (shared.schema()[c].value_type != ValueType::unsupported) {
            shared.read_chunk(g, c, got[t][i], t);
          }
        }
      });
    }
    for (std::thread& th : pool) th.join();
  }
  for (std::size_t i = 0; i < groups * columns; ++i) {
    const std::size_t g = i / columns, c = i % columns;
    const std::vector<std::size_t> one{c};
    const bool readable = serial.schema()[c].value_type != ValueType::unsupported;
    const Table want = readable ? serial.read_row_group(g, one) : Table{};
    for (unsigned t = 0; t < kThreads; ++t) {
      EXPECT_EQ(nulls[t][i], serial.chunk(g, c).statistics.null_count) << i;
      if (!readable) continue;
      const Column& a = got[t][i];
      const Column& b = want.columns[0];
      EXPECT_EQ(a.validity, b.validity) << i;
      ASSERT_EQ(a.size(), b.size()) << i;
      if (b.descriptor.value_type == ValueType::float64) {
        for (std::size_t k = 0; k < b.size(); ++k) {
          const double u = a.as<double>()[k], v = b.as<double>()[k];
          EXPECT_TRUE(u == v || (std::isnan(u) && std::isnan(v))) << i << " row " << k;
        }
      } else if (b.descriptor.value_type != ValueType::float32) {
        EXPECT_TRUE(a.values == b.values) << i;
      }
    }
  }
}

TEST(ParquetReader, ZeroRowsHasSchemaAndNoGroups) {
  const auto reader = ParquetReader::open(fixture("zero_rows.parquet"));
  EXPECT_EQ(reader.num_rows(), 0);
  EXPECT_EQ(reader.num_row_groups(), 0u);
  EXPECT_EQ(reader.schema().size(), 7u);
}

TEST(ParquetReader, TooLargeRowGroupIsRefusedNotAllocated) {
  ReaderOptions o;
  o.max_chunk_bytes = 1000;  // smaller than one 5000-row column chunk
  const auto reader = ParquetReader::open(fixture("flat_zstd.parquet"), o);
  const Diagnostic d = test::expect_input_error([&] { (void)reader.read_row_group(0); });
  EXPECT_EQ(d.code, "parquet-too-large");
}

}  // namespace
}  // namespace mountscreen::io::parquet
