// A partitioned dataset: a directory of part files `part-RRRRR.parquet` (RRRRR the
// part's 0-based index, five digits or more) and a manifest `manifest.json`, written
// last, once every part is complete. The manifest lists the parts in row order with
// the rows each holds, its size in bytes and a CRC-32 of its bytes, and the
// provenance of the whole (for a generated dataset: setup text, method, seed, n).
// A directory without a manifest is an interrupted write, or a set of part files
// gathered by hand (read as one table in name order); with one, the reader reads
// exactly the listed parts in the manifest's order and refuses a directory whose
// parts do not match it (check_parts).
//
// The manifest is JSON:
//   {"format": "mountscreen-parts", "version": 1, "rows": [begin, end),
//    "provenance": {"key": "value", ...},
//    "parts": [{"file": "part-00000.parquet", "rows": [b, e], "bytes": B,
//               "crc32": "89abcdef"}, ...]}
// with part k's rows beginning where part k - 1's end.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mountscreen::io {

inline constexpr const char* kManifestName = "manifest.json";

struct ManifestPart {
  std::string file;                  // name inside the directory
  std::uint64_t begin = 0, end = 0;  // rows [begin, end) of the whole
  std::uint64_t bytes = 0;           // file size
  std::string crc32;                 // 8 lower-case hex digits (zlib's CRC-32)
};

struct Manifest {
  std::uint64_t begin = 0, end = 0;  // rows of the whole: the parts' union
  std::vector<std::pair<std::string, std::string>> provenance;  // in the order written
  std::vector<ManifestPart> parts;                              // in row order
};

// "part-00042.parquet".
std::string part_file_name(std::uint64_t k);

// The manifest as JSON text, and back. parse_manifest throws InputError
// (dataset-bad-manifest, naming `path`) for text that is not such a manifest or whose
// parts do not follow each other.
std::string manifest_json(const Manifest& m);
Manifest parse_manifest(const std::string& text, const std::string& path);

// The manifest of directory `dir`; nullopt when it has none. InputError as
// parse_manifest, or dataset-bad-manifest when it cannot be read.
std::optional<Manifest> read_manifest(const std::string& dir);

// Writes dir/manifest.json through an AtomicFile (RunError write-failed).
void write_manifest(const std::string& dir, const Manifest& m);

// The CRC-32 of a file's bytes, as 8 hex digits, and its size; RunError
// (read-failed) when it cannot be read.
std::pair<std::string, std::uint64_t> file_crc32(const std::string& path);

// Checks the part files found in `dir` (their names, as the reader lists them)
// against `m`: InputError naming the first part that is listed but absent
// (dataset-part-missing), shorter than listed (dataset-part-truncated), of another
// size (dataset-part-changed), or present but not listed (dataset-part-unlisted).
// Returns the paths of the listed parts, in the manifest's order.
std::vector<std::string> check_parts(const std::string& dir, const Manifest& m,
                                     std::span<const std::string> found);

// Reads every part of `m` in `dir` and compares its CRC-32 with the manifest's:
// InputError dataset-part-changed naming the first part that differs. Reads every
// byte (`screen inspect` does it; opening a dataset does not).
void verify_checksums(const std::string& dir, const Manifest& m);

}  // namespace mountscreen::io
