// Output files are written whole or not at all, by every writer of the program
// (Parquet, CSV, HTML reports, traces, rule files rewritten by `tune --write`).
//
// The bytes go to a temporary beside the target, in the same directory so that the
// final rename is atomic: `<target>.tmp-<host>-<pid>-XXXXXX`. commit() flushes it
// to disk (fsync), renames it over the target and syncs the directory; anything else
// -- an error, an exception unwinding past the AtomicFile, a signal handled by
// remove_temporaries_on_signal() -- removes it. A temporary of the same target left
// by a run that was killed outright (SIGKILL, a power cut) names a process of this
// host that no longer exists: the next AtomicFile of that target removes it.
//
// Errors (no such directory, no permission, a full disk) are run failures:
// RunError with the diagnostic `write-failed` naming the target (exit code 1).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace mountscreen::io {

class AtomicFile {
 public:
  // Creates the temporary (mode 0644); first removes the stale temporaries of `path`
  // (see above), which stale_temporaries_removed() lists.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // an uncommitted temporary is removed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // The temporary's descriptor, for writers that issue their own write(2) calls; it
  // stays owned by this object.
  [[nodiscard]] int fd() const noexcept { return fd_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] const std::vector<std::string>& stale_temporaries_removed() const noexcept {
    return stale_;
  }

  // Appends all of `bytes` (retrying short writes); RunError on failure.
  void write(std::string_view bytes);
  // fsync, rename over the target, fsync of the directory; RunError on failure (the
  // temporary is then removed). At most once.
  void commit();
  // Removes the temporary now (idempotent).
  void discard() noexcept;

  // Throws RunError(write-failed) about this file: for writers that detect an error
  // of their own on fd().
  [[noreturn]] void fail(const std::string& what) const;

 private:
  std::string path_, tmp_;
  int fd_ = -1;
  int registered_ = -1;  // its index in the table remove_temporaries_on_signal() reads
  bool committed_ = false;
  std::vector<std::string> stale_;
};

// A name beside `target` for an intermediate file of this process,
// `<target>.tmp-<host>-<pid>-<tag>`: the next AtomicFile of `target` removes it when
// this process has died without removing it (as its own temporaries).
std::string intermediate_path(const std::string& target, const std::string& tag);

// Writes `contents` to `path` through an AtomicFile.
void write_file_atomically(const std::string& path, std::string_view contents);

// Removes the temporary of every AtomicFile alive now. Async-signal-safe (it only
// calls unlink): for a SIGINT/SIGTERM/SIGHUP handler that then ends the process. The
// library never installs a handler itself; the `screen` program does.
void remove_temporaries_on_signal() noexcept;

}  // namespace mountscreen::io
