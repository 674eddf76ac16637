// A directory of its own under the system's temporary directory ($TMPDIR), removed
// with everything in it when the object goes: where the module lets the engine write
// files the caller did not ask for (generate's arrays, suggest's rule file).
#pragma once

#include <fmt/format.h>
#include <stdlib.h>

#include <filesystem>
#include <string>

#include "engine/diag/diagnostic.hpp"

namespace mountscreen::python {

class TemporaryDirectory {
 public:
  TemporaryDirectory() {
    std::string pattern = (std::filesystem::temp_directory_path() / "mountscreen-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      Diagnostic d;
      d.code = "write-failed";
      d.message = fmt::format("cannot create a temporary directory in {}",
                              std::filesystem::temp_directory_path().string());
      d.hint = "set TMPDIR to a writable directory";
      throw RunError(std::move(d));
    }
    path_ = pattern;
  }
  ~TemporaryDirectory() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace mountscreen::python
