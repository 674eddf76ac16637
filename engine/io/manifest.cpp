#include "engine/io/manifest.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/diag/diagnostic.hpp"
#include "engine/io/atomic_file.hpp"

namespace mountscreen::io {

namespace {

[[noreturn]] void bad_manifest(const std::string& path, const std::string& message) {
  Diagnostic d;
  d.code = "dataset-bad-manifest";
  d.span.file = path;
  d.message = message;
  d.hint =
      "the manifest is written by `screen generate` with --parts or under mpirun; "
      "generate the dataset again";
  throw InputError(std::move(d));
}

[[noreturn]] void bad_part(const std::string& code, const std::string& path,
                           const std::string& message, const std::string& hint) {
  Diagnostic d;
  d.code = code;
  d.span.file = path;
  d.message = message;
  d.hint = hint;
  throw InputError(std::move(d));
}

std::string join(const std::string& dir, const std::string& file) {
  return (std::filesystem::path(dir) / file).string();
}

}  // namespace

std::string part_file_name(std::uint64_t k) { return fmt::format("part-{:05}.parquet", k); }

std::string manifest_json(const Manifest& m) {
  nlohmann::ordered_json j;
  j["format"] = "mountscreen-parts";
  j["version"] = 1;
  j["rows"] = {m.begin, m.end};
  nlohmann::ordered_json prov = nlohmann::ordered_json::object();
  for (const auto& [k, v] : m.provenance) prov[k] = v;
  j["provenance"] = prov;
  nlohmann::ordered_json parts = nlohmann::ordered_json::array();
  for (const ManifestPart& p : m.parts) {
    parts.push_back(
        {{"file", p.file}, {"rows", {p.begin, p.end}}, {"bytes", p.bytes}, {"crc32", p.crc32}});
  }
  j["parts"] = parts;
  return j.dump(1) + "\n";
}

Manifest parse_manifest(const std::string& text, const std::string& path) {
  Manifest m;
  try {
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
    if (j.at("format").get<std::string>() != "mountscreen-parts")
      bad_manifest(path, "not a mountscreen manifest");
    if (j.at("version").get<int>() != 1) {
      bad_manifest(path, fmt::format("manifest version {} is not 1", j.at("version").get<int>()));
    }
    m.begin = j.at("rows").at(0).get<std::uint64_t>();
    m.end = j.at("rows").at(1).get<std::uint64_t>();
    for (const auto& [k, v] : j.at("provenance").items())
      m.provenance.emplace_back(k, v.get<std::string>());
    for (const auto& p : j.at("parts")) {
      ManifestPart part;
      part.file = p.at("file").get<std::string>();
      part.begin = p.at("rows").at(0).get<std::uint64_t>();
      part.end = p.at("rows").at(1).get<std::uint64_t>();
      part.bytes = p.at("bytes").get<std::uint64_t>();
      part.crc32 = p.at("crc32").get<std::string>();
      m.parts.push_back(std::move(part));
    }
  } catch (const nlohmann::json::exception& e) {
    // nlohmann's messages name its own types; say what is wrong in our terms.
    bad_manifest(path, e.id == 101 ? "the manifest is not valid JSON"
                                   : "the manifest lacks a field or has one of the wrong type");
  }
  std::uint64_t at = m.begin;
  for (const ManifestPart& p : m.parts) {
    if (p.begin != at || p.end < p.begin || p.file.empty() ||
        p.file.find('/') != std::string::npos) {
      bad_manifest(path, fmt::format("part '{}' does not follow the part before it (rows [{}, {}))",
                                     p.file, p.begin, p.end));
    }
    at = p.end;
  }
  if (at != m.end || m.parts.empty())
    bad_manifest(path, "the parts' rows do not make up the dataset's");
  return m;
}

std::optional<Manifest> read_manifest(const std::string& dir) {
  const std::string path = join(dir, kManifestName);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) bad_manifest(path, "the manifest cannot be read");
  return parse_manifest(text.str(), path);
}

void write_manifest(const std::string& dir, const Manifest& m) {
  write_file_atomically(join(dir, kManifestName), manifest_json(m));
}

std::pair<std::string, std::uint64_t> file_crc32(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  const auto failed = [&](int err) {
    if (fd >= 0) ::close(fd);
    Diagnostic d;
    d.code = "read-failed";
    d.span.file = path;
    d.message = fmt::format("cannot read the file: {}", std::strerror(err));
    throw RunError(std::move(d));
  };
  if (fd < 0) failed(errno);
  std::vector<unsigned char> buffer(std::size_t{1} << 20);
  uLong crc = crc32(0L, Z_NULL, 0);
  std::uint64_t size = 0;
  for (;;) {
    const ssize_t got = ::read(fd, buffer.data(), buffer.size());
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) failed(errno);
    if (got == 0) break;
    crc = crc32(crc, buffer.data(), static_cast<uInt>(got));
    size += static_cast<std::uint64_t>(got);
  }
  ::close(fd);
  return {fmt::format("{:08x}", crc), size};
}

std::vector<std::string> check_parts(const std::string& dir, const Manifest& m,
                                     std::span<const std::string> found) {
  const std::string manifest = join(dir, kManifestName);
  std::vector<std::string> paths;
  for (const ManifestPart& p : m.parts) {
    const std::string path = join(dir, p.file);
    std::error_code ec;
    const bool present = std::find(found.begin(), found.end(), path) != found.end();
    const std::uint64_t size = present ? std::filesystem::file_size(path, ec) : 0;
    if (!present || ec) {
      bad_part("dataset-part-missing", path,
               fmt::format("part '{}' of the dataset is missing (rows [{}, {}) of {})", p.file,
                           p.begin, p.end, manifest),
               "the dataset is incomplete: restore the part or generate the dataset again");
    }
    if (size < p.bytes) {
      bad_part("dataset-part-truncated", path,
               fmt::format("part '{}' is truncated: {} bytes of the {} that {} lists", p.file, size,
                           p.bytes, manifest),
               "the part was cut short (a copy or a disk that filled up): restore it or generate "
               "the dataset again");
    }
    if (size != p.bytes) {
      bad_part("dataset-part-changed", path,
               fmt::format("part '{}' has {} bytes, not the {} that {} lists", p.file, size,
                           p.bytes, manifest),
               "the part was replaced after the manifest was written: generate the dataset again");
    }
    paths.push_back(path);
  }
  for (const std::string& f : found) {
    if (std::find(paths.begin(), paths.end(), f) == paths.end()) {
      bad_part("dataset-part-unlisted", f,
               fmt::format("'{}' is not a part that {} lists",
                           std::filesystem::path(f).filename().string(), manifest),
               "remove the file from the dataset's directory, or generate the dataset again");
    }
  }
  return paths;
}

void verify_checksums(const std::string& dir, const Manifest& m) {
  for (const ManifestPart& p : m.parts) {
    const std::string path = join(dir, p.file);
    const auto [crc, bytes] = file_crc32(path);
    if (crc != p.crc32 || bytes != p.bytes) {
      bad_part("dataset-part-changed", path,
               fmt::format("part '{}' has CRC-32 {}, not the {} that {} lists", p.file, crc,
                           p.crc32, join(dir, kManifestName)),
               "the part's bytes changed after the manifest was written (a damaged copy?): "
               "restore it or generate the dataset again");
    }
  }
}

}  // namespace mountscreen::io
