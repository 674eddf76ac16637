// Diagnostics are data: every user-facing problem (a bad setup file, a rule that
// does not bind, a corrupt Parquet file) is a Diagnostic value with a stable code,
// a source span, a message and an optional hint. They are collected so that one run
// can report several, and rendered separately as text or JSON.
//
// Policy (docs/errors.md is the catalogue):
//  - `code` is a stable kebab-case word such as "setup-missing-key"; never a number.
//  - Internal names (C++ types, library messages) never reach `message`.
//  - Exceptions abort a run; the CLI catches `InputError` and exits with code 2.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mountscreen {

enum class Severity { error, warning, note };

std::string_view to_string(Severity s);

// Where a diagnostic points. `line` and `column` are 1-based (0 = unknown); `length`
// is the number of columns to underline. Binary inputs use `byte_offset` instead.
struct SourceSpan {
  std::string file;
  std::uint32_t line = 0;
  std::uint32_t column = 0;
  std::uint32_t length = 1;
  std::optional<std::uint64_t> byte_offset;
};

struct Diagnostic {
  std::string code;
  Severity severity = Severity::error;
  SourceSpan span;
  std::string message;
  std::string hint;                     // empty when there is nothing to add
  std::vector<std::string> candidates;  // e.g. the names a "did you mean" chose from
};

// A growable list with the one query every caller needs.
class Diagnostics {
 public:
  void add(Diagnostic d) { items_.push_back(std::move(d)); }
  void append(const Diagnostics& other) {
    items_.insert(items_.end(), other.items_.begin(), other.items_.end());
  }
  [[nodiscard]] bool has_errors() const;
  [[nodiscard]] bool empty() const { return items_.empty(); }
  [[nodiscard]] std::size_t size() const { return items_.size(); }
  [[nodiscard]] const std::vector<Diagnostic>& items() const { return items_; }
  auto begin() const { return items_.begin(); }
  auto end() const { return items_.end(); }

 private:
  std::vector<Diagnostic> items_;
};

// Renders `file:line:col: error[code]: message`, then (when `source` holds the text
// of the file) the offending line with a caret under the span, then `help: hint`.
// Binary spans render as `file: byte N: error[code]: message`.
std::string render_text(const Diagnostic& d, std::string_view source = {});
std::string render_text(const Diagnostics& ds, std::string_view source = {});

// A JSON array of objects {code, severity, file, line, column, length, byte_offset,
// message, hint, candidates}; absent fields are omitted.
std::string render_json(const Diagnostics& ds);

// Thrown when input is unusable; carries every diagnostic found so far, and the
// text of the input so that the renderer can show the offending line.
class InputError : public std::runtime_error {
 public:
  InputError(Diagnostics diagnostics, std::string source_text = {});
  explicit InputError(Diagnostic d, std::string source_text = {});
  [[nodiscard]] const Diagnostics& diagnostics() const { return diagnostics_; }
  [[nodiscard]] const std::string& source_text() const { return source_text_; }

 private:
  Diagnostics diagnostics_;
  std::string source_text_;
};

// Throws an InputError of one error without a place in a file (a bad option or
// argument): `code`, `message` and `hint` (empty: none).
[[noreturn]] void throw_input_error(std::string code, std::string message, std::string hint = {});

// Thrown when a run fails for a reason outside its input (an output that cannot be
// written: no space, no permission): exit code 1, rendered like an InputError.
class RunError : public std::runtime_error {
 public:
  explicit RunError(Diagnostic d);
  [[nodiscard]] const Diagnostics& diagnostics() const { return diagnostics_; }

 private:
  Diagnostics diagnostics_;
};

}  // namespace mountscreen
