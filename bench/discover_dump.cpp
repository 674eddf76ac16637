// The input of bench/peer/discover_numpy.py: the metric and the named columns of the
// search part of `screen suggest` (the same split by id), as raw little-endian float64,
// column after column, after a header of two int64 (rows, columns including the metric).
//
//   discover_dump DATA OUT.bin METRIC COLUMN... [--holdout H] [--seed S]
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "engine/discover/table.hpp"

int main(int argc, char** argv) {
  using namespace mountscreen;
  if (argc < 5) {
    std::fprintf(stderr,
                 "usage: discover_dump DATA OUT.bin METRIC COLUMN... [--holdout H] [--seed S]\n");
    return 2;
  }
  double holdout = 0.3;
  std::uint64_t seed = 1;
  std::vector<std::string> names;
  for (int i = 4; i < argc; ++i) {
    if (std::strcmp(argv[i], "--holdout") == 0 && i + 1 < argc) {
      holdout = std::stod(argv[++i]);
    } else if (std::strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
      seed = std::stoull(argv[++i]);
    } else {
      names.emplace_back(argv[i]);
    }
  }
  const auto data = io::Dataset::open(argv[1]);
  const discover::Table t = discover::read_table(data, argv[3], names);
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < t.ids.size(); ++i) {
    if (!(holdout > 0 && discover::in_check_part(t.ids[i], holdout, seed))) rows.push_back(i);
  }
  std::ofstream out(argv[2], std::ios::binary);
  const std::int64_t header[2] = {static_cast<std::int64_t>(rows.size()),
                                  static_cast<std::int64_t>(names.size() + 1)};
  out.write(reinterpret_cast<const char*>(header), sizeof header);
  std::vector<double> col(rows.size());
  auto put = [&](const std::vector<double>& v) {
    for (std::size_t k = 0; k < rows.size(); ++k) col[k] = v[rows[k]];
    out.write(reinterpret_cast<const char*>(col.data()),
              static_cast<std::streamsize>(col.size() * sizeof(double)));
  };
  put(t.metric);
  for (const auto& v : t.values) put(v);
  return out ? 0 : 1;
}
