#include "engine/dist/reducer.hpp"

#include <nlohmann/json.hpp>

#include "engine/diag/diagnostic.hpp"

namespace mountscreen::dist {

namespace {

// What settle() exchanges of each rank's outcome, one byte per rank.
enum Outcome : char { kOk = 'o', kPeerFailed = 'p', kFailed = 'f', kFailedAnnounced = 'a' };

nlohmann::json to_json(const Diagnostic& d) {
  nlohmann::json j{{"code", d.code},
                   {"severity", static_cast<int>(d.severity)},
                   {"file", d.span.file},
                   {"line", d.span.line},
                   {"column", d.span.column},
                   {"length", d.span.length},
                   {"message", d.message},
                   {"hint", d.hint},
                   {"candidates", d.candidates}};
  if (d.span.byte_offset) j["byte_offset"] = *d.span.byte_offset;
  return j;
}

Diagnostic from_json(const nlohmann::json& j) {
  Diagnostic d;
  d.code = j.at("code").get<std::string>();
  d.severity = static_cast<Severity>(j.at("severity").get<int>());
  d.span.file = j.at("file").get<std::string>();
  d.span.line = j.at("line").get<std::uint32_t>();
  d.span.column = j.at("column").get<std::uint32_t>();
  d.span.length = j.at("length").get<std::uint32_t>();
  if (j.contains("byte_offset")) d.span.byte_offset = j.at("byte_offset").get<std::uint64_t>();
  d.message = j.at("message").get<std::string>();
  d.hint = j.at("hint").get<std::string>();
  d.candidates = j.at("candidates").get<std::vector<std::string>>();
  return d;
}

nlohmann::json to_json(const Diagnostics& ds) {
  nlohmann::json a = nlohmann::json::array();
  for (const Diagnostic& d : ds) a.push_back(to_json(d));
  return a;
}

}  // namespace

std::string serialize_error(std::exception_ptr e) {
  nlohmann::json j;
  try {
    std::rethrow_exception(e);
  } catch (const InputError& x) {
    j = {{"kind", "input"}, {"diagnostics", to_json(x.diagnostics())}, {"source", x.source_text()}};
  } catch (const RunError& x) {
    j = {{"kind", "run"}, {"diagnostics", to_json(x.diagnostics())}};
  } catch (const std::exception& x) {
    j = {{"kind", "other"}, {"what", x.what()}};
  } catch (...) {
    j = {{"kind", "other"}, {"what", "unknown error"}};
  }
  return j.dump();
}

void rethrow_serialized(const std::string& bytes) {
  const nlohmann::json j = nlohmann::json::parse(bytes);
  const std::string kind = j.at("kind").get<std::string>();
  if (kind == "other") throw std::runtime_error(j.at("what").get<std::string>());
  Diagnostics ds;
  for (const auto& d : j.at("diagnostics")) ds.add(from_json(d));
  if (kind == "input") throw InputError(std::move(ds), j.at("source").get<std::string>());
  // A RunError carries one diagnostic (diagnostic.hpp).
  throw RunError(ds.empty() ? Diagnostic{} : ds.items().front());
}

void Reducer::settle(std::exception_ptr local) {
  if (size() == 1) {  // nothing to agree on: the one-process path stays as it was
    if (!local) return;
    settled_ = true;
    std::rethrow_exception(local);
  }
  char mine = kOk;
  if (local) {
    mine = announced() ? kFailedAnnounced : kFailed;
    try {
      std::rethrow_exception(local);
    } catch (const PeerFailed&) {
      mine = kPeerFailed;
    } catch (...) {
    }
  }
  const std::vector<std::string> outcomes = all_gather(std::string_view(&mine, 1));
  std::vector<int> announcers;
  int chosen = -1;
  bool stopped = false;
  for (int r = 0; r < size(); ++r) {
    const char o = outcomes[static_cast<std::size_t>(r)].at(0);
    if (o == kFailedAnnounced) announcers.push_back(r);
    if ((o == kFailed || o == kFailedAnnounced) && chosen < 0) chosen = r;
    stopped = stopped || o == kPeerFailed;
  }
  collect_notices(announcers);
  if (chosen < 0) {
    if (!stopped) return;
    // A rank stopped for a failure that no rank reports: an invariant of the callers.
    settled_ = true;
    throw std::logic_error("a rank stopped for another's failure, but none failed");
  }
  std::string bytes;
  if (rank() == chosen) bytes = serialize_error(local);
  broadcast(bytes, chosen);
  settled_ = true;
  if (rank() == chosen) std::rethrow_exception(local);
  rethrow_serialized(bytes);
}

Range part_range(std::uint64_t n, std::uint64_t parts, std::uint64_t k) {
  const std::uint64_t base = n / parts, extra = n % parts;
  const std::uint64_t begin = k * base + std::min(k, extra);
  return {begin, begin + base + (k < extra ? 1 : 0)};
}

}  // namespace mountscreen::dist
