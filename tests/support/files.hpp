// Small file helpers for tests.
#pragma once

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

namespace mountscreen::fixtures {

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh empty directory under the system temp dir, removed with everything in it
// when the object goes out of scope (also when an assertion returns early). Unique
// even among processes that run at once (mkdtemp): mountscreen-TAG-XXXXXX. Throws
// std::system_error when the directory cannot be made.
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "test") {
    std::string name =
        (std::filesystem::temp_directory_path() / ("mountscreen-" + tag + "-XXXXXX")).string();
    if (::mkdtemp(name.data()) == nullptr)
      throw std::system_error(errno, std::generic_category(), "mkdtemp " + name);
    path_ = name;
  }
  ~TempDir() {
    std::error_code ec;  // a destructor must not throw; a leftover is not a test failure
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  // dir/name, for the interfaces that take a path as a string.
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// Writes `text` to dir/name (a rule file, a small CSV) and returns the path.
inline std::string write_text(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace mountscreen::fixtures
