#include "engine/generate/parts.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/io/manifest.hpp"

namespace mountscreen::generate {

namespace {

[[noreturn]] void directory_failed(const std::string& dir, const std::string& what,
                                   const std::error_code& ec) {
  Diagnostic d;
  d.code = "write-failed";
  d.span.file = dir;
  d.message = fmt::format("{}: {}", what, ec.message());
  d.hint =
      "choose a directory that this user may create and write (the ranks' nodes must all see it)";
  throw RunError(std::move(d));
}

// Whether `name` is a part file of this layout's naming, "part-<digits>.parquet".
std::optional<std::uint64_t> part_index(const std::string& name) {
  constexpr std::string_view prefix = "part-", suffix = ".parquet";
  if (name.size() <= prefix.size() + suffix.size() || !name.starts_with(prefix) ||
      !name.ends_with(suffix)) {
    return std::nullopt;
  }
  const std::string digits =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  return std::stoull(digits);
}

}  // namespace

PartsSummary generate_parts(const Setup& setup, const SamplingSpec& spec, const std::string& dir,
                            const Options& options, const PartsOptions& parts_options,
                            dist::Reducer& reducer) {
  const auto start_time = std::chrono::steady_clock::now();
  const int rank = reducer.rank(), ranks = reducer.size();
  const std::uint64_t begin = options.begin;
  const std::uint64_t end = options.end == 0 ? spec.n : options.end;
  const std::uint64_t parts =
      parts_options.parts == 0 ? static_cast<std::uint64_t>(ranks) : parts_options.parts;

  reducer.settled([&] {
    if (!(begin < end && end <= spec.n)) {
      // generate() says so in its words for the first part.
      Options o = options;
      o.end = end;
      (void)generate(setup, spec, dir, o);
    }
    if (parts > end - begin) {
      Diagnostic d;
      d.code = "generate-bad-parts";
      d.message = fmt::format("{} parts of {} rows would leave parts empty", parts, end - begin);
      d.hint = ranks > 1 ? "run on fewer ranks, or give --parts K with K at most the number of rows"
                         : "give --parts K with K at most the number of rows";
      throw InputError(std::move(d));
    }
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir, ec)) {
      directory_failed(dir, "cannot create the dataset's directory",
                       ec ? ec : std::make_error_code(std::errc::not_a_directory));
    }
    if (rank == 0) {
      std::filesystem::remove(std::filesystem::path(dir) / io::kManifestName, ec);
      if (ec) directory_failed(dir, "cannot remove the manifest of the dataset written before", ec);
    }
  });

  // Every rank writes parts rank, rank + P, ...
  PartsSummary out;
  out.parts = parts;
  std::vector<io::ManifestPart> written;
  std::uint64_t local_rows = 0;
  for (std::uint64_t k = static_cast<std::uint64_t>(rank); k < parts;
       k += static_cast<std::uint64_t>(ranks)) {
    local_rows +=
        dist::part_range(end - begin, parts, k).end - dist::part_range(end - begin, parts, k).begin;
  }
  // Stopped by the caller (its flag or its executor's stop request), not by a peer.
  const auto cancelled = [&] {
    return (options.cancel != nullptr && options.cancel->load()) ||
           (options.executor != nullptr && options.executor->stop_requested());
  };
  std::exception_ptr failure;
  try {
    std::atomic<bool> stop{false};
    std::uint64_t done_before = 0;
    for (std::uint64_t k = static_cast<std::uint64_t>(rank); k < parts;
         k += static_cast<std::uint64_t>(ranks)) {
      const dist::Range r = dist::part_range(end - begin, parts, k);
      Options o = options;
      o.begin = begin + r.begin;
      o.end = begin + r.end;
      o.cancel = &stop;
      o.progress = [&](std::uint64_t done, std::uint64_t) {
        if (reducer.peer_failed() || cancelled()) stop = true;
        if (rank == 0 && options.progress) options.progress(done_before + done, local_rows);
      };
      const std::string path = (std::filesystem::path(dir) / io::part_file_name(k)).string();
      Summary s;
      try {
        s = generate(setup, spec, path, o);
      } catch (const Cancelled&) {
        if (!cancelled()) throw dist::PeerFailed();
        throw;
      }
      done_before += s.rows;
      out.total.rows += s.rows;
      for (int st = 0; st < kStatusCount; ++st)
        out.total.rows_by_status[st] += s.rows_by_status[st];
      out.total.threads = std::max(out.total.threads, s.threads);
      const auto [crc, bytes] = io::file_crc32(path);
      written.push_back({io::part_file_name(k), o.begin, o.end, bytes, crc});
      ++out.local_parts;
    }
  } catch (...) {
    failure = std::current_exception();
    try {
      std::rethrow_exception(failure);
    } catch (const dist::PeerFailed&) {
    } catch (...) {
      reducer.announce_failure();
    }
  }
  reducer.settle(failure);

  // Totals on every rank; the parts' entries on rank 0.
  std::vector<std::uint64_t> counts(1 + kStatusCount);
  counts[0] = out.total.rows;
  std::copy(out.total.rows_by_status.begin(), out.total.rows_by_status.end(), counts.begin() + 1);
  reducer.sum(counts);
  out.total.rows = counts[0];
  std::copy(counts.begin() + 1, counts.end(), out.total.rows_by_status.begin());
  nlohmann::json mine = nlohmann::json::array();
  for (const io::ManifestPart& p : written) {
    mine.push_back({{"k", *part_index(p.file)},
                    {"b", p.begin},
                    {"e", p.end},
                    {"bytes", p.bytes},
                    {"crc", p.crc32}});
  }
  const std::vector<std::string> all = reducer.gather(mine.dump());

  reducer.settled([&] {
    if (rank != 0) return;
    io::Manifest m;
    m.begin = begin;
    m.end = end;
    m.provenance = {{"setup_file", setup.source_name},
                    {"setup", setup.source_text},
                    {"method", std::string(to_string(spec.method))},
                    {"seed", std::to_string(spec.seed)},
                    {"n", std::to_string(spec.n)}};
    m.provenance.insert(m.provenance.end(), parts_options.provenance.begin(),
                        parts_options.provenance.end());
    m.parts.resize(parts);
    for (const std::string& bytes : all) {
      for (const auto& p : nlohmann::json::parse(bytes)) {
        const auto k = p.at("k").get<std::uint64_t>();
        m.parts.at(k) = {io::part_file_name(k), p.at("b").get<std::uint64_t>(),
                         p.at("e").get<std::uint64_t>(), p.at("bytes").get<std::uint64_t>(),
                         p.at("crc").get<std::string>()};
      }
    }
    // Part files of an earlier run of this directory that this layout does not have.
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      const auto k = part_index(e.path().filename().string());
      if (k && *k >= parts) std::filesystem::remove(e.path(), ec);
    }
    io::write_manifest(dir, m);
  });

  std::vector<double> seconds{
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count()};
  reducer.max(seconds);
  out.total.seconds = seconds[0];
  return out;
}

}  // namespace mountscreen::generate
