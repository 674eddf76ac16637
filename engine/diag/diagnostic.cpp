#include "engine/diag/diagnostic.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

namespace mountscreen {

std::string_view to_string(Severity s) {
  switch (s) {
    case Severity::error:
      return "error";
    case Severity::warning:
      return "warning";
    case Severity::note:
      return "note";
  }
  return "error";
}

bool Diagnostics::has_errors() const {
  return std::any_of(items_.begin(), items_.end(),
                     [](const Diagnostic& d) { return d.severity == Severity::error; });
}

namespace {

// The text of 1-based line `line`, without its line terminator.
std::string_view line_of(std::string_view source, std::uint32_t line) {
  std::size_t start = 0;
  for (std::uint32_t l = 1; l < line; ++l) {
    const std::size_t nl = source.find('\n', start);
    if (nl == std::string_view::npos) return {};
    start = nl + 1;
  }
  std::size_t end = source.find('\n', start);
  if (end == std::string_view::npos) end = source.size();
  std::string_view text = source.substr(start, end - start);
  if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
  return text;
}

}  // namespace

std::string render_text(const Diagnostic& d, std::string_view source) {
  std::string out;
  const SourceSpan& s = d.span;
  if (!s.file.empty()) out += s.file;
  if (s.line > 0) {
    out += fmt::format(":{}:{}", s.line, std::max<std::uint32_t>(s.column, 1));
  } else if (s.byte_offset) {
    out += fmt::format(": byte {}", *s.byte_offset);
  }
  if (!out.empty()) out += ": ";
  out += fmt::format("{}[{}]: {}\n", to_string(d.severity), d.code, d.message);
  if (s.line > 0 && !source.empty()) {
    const std::string_view text = line_of(source, s.line);
    if (!text.empty()) {
      const std::string gutter = fmt::format("{:>5} | ", s.line);
      out += gutter;
      out += text;
      out += '\n';
      std::string marker(gutter.size() - 2, ' ');
      marker += "| ";
      const std::uint32_t col = std::max<std::uint32_t>(s.column, 1);
      for (std::uint32_t i = 1; i < col && i - 1 < text.size(); ++i) {
        marker += text[i - 1] == '\t' ? '\t' : ' ';
      }
      marker += '^';
      if (s.length > 1) marker.append(s.length - 1, '~');
      out += marker;
      out += '\n';
    }
  }
  if (!d.hint.empty()) out += fmt::format("  help: {}\n", d.hint);
  return out;
}

std::string render_text(const Diagnostics& ds, std::string_view source) {
  std::string out;
  for (const auto& d : ds) out += render_text(d, source);
  return out;
}

std::string render_json(const Diagnostics& ds) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& d : ds) {
    nlohmann::json j;
    j["code"] = d.code;
    j["severity"] = std::string(to_string(d.severity));
    if (!d.span.file.empty()) j["file"] = d.span.file;
    if (d.span.line > 0) {
      j["line"] = d.span.line;
      j["column"] = d.span.column;
      j["length"] = d.span.length;
    }
    if (d.span.byte_offset) j["byte_offset"] = *d.span.byte_offset;
    j["message"] = d.message;
    if (!d.hint.empty()) j["hint"] = d.hint;
    if (!d.candidates.empty()) j["candidates"] = d.candidates;
    arr.push_back(std::move(j));
  }
  return arr.dump(2);
}

void throw_input_error(std::string code, std::string message, std::string hint) {
  Diagnostic d;
  d.code = std::move(code);
  d.message = std::move(message);
  d.hint = std::move(hint);
  throw InputError(std::move(d));
}

InputError::InputError(Diagnostics diagnostics, std::string source_text)
    : std::runtime_error(diagnostics.empty() ? std::string("invalid input")
                                             : diagnostics.items().front().message),
      diagnostics_(std::move(diagnostics)),
      source_text_(std::move(source_text)) {}

InputError::InputError(Diagnostic d, std::string source_text)
    : InputError(
          [&] {
            Diagnostics ds;
            ds.add(std::move(d));
            return ds;
          }(),
          std::move(source_text)) {}

RunError::RunError(Diagnostic d) : std::runtime_error(d.message) { diagnostics_.add(std::move(d)); }

}  // namespace mountscreen
