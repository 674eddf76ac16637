#include "engine/io/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

#include "engine/diag/diagnostic.hpp"

namespace mountscreen::io {

namespace {

// The temporaries alive now, for a signal handler: a fixed table of pointers to
// strings owned by their AtomicFile (an entry is cleared before its string dies).
// Beyond kTemporaries files open at once a temporary is still removed by its destructor,
// only not by a signal.
constexpr int kTemporaries = 64;
std::array<std::atomic<const char*>, kTemporaries> g_temporaries{};

int register_temporary(const char* tmp) {
  for (int i = 0; i < kTemporaries; ++i) {
    const char* expected = nullptr;
    if (g_temporaries[static_cast<std::size_t>(i)].compare_exchange_strong(expected, tmp)) return i;
  }
  return -1;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "host";
  std::string h(buf);
  for (char& c : h) {
    if (c == '/' || c == '-') c = '_';  // the name's separators
  }
  return h;
}

[[noreturn]] void write_failed(const std::string& path, const std::string& what) {
  Diagnostic d;
  d.code = "write-failed";
  d.span.file = path;
  d.message = fmt::format("cannot write '{}': {}", path, what);
  d.hint = "check that the directory exists, is writable and has space";
  throw RunError(std::move(d));
}

// `<name>.tmp-<host>-<pid>-XXXXXX` beside `path`, of this host, whose process is gone.
std::vector<std::string> remove_stale(const std::string& path, const std::string& host) {
  namespace fs = std::filesystem;
  std::vector<std::string> removed;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = target.filename().string() + ".tmp-" + host + "-";
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const auto dash = rest.find('-');
    if (dash == std::string::npos || dash == 0) continue;
    pid_t pid = 0;
    try {
      pid = static_cast<pid_t>(std::stol(rest.substr(0, dash)));
    } catch (const std::exception&) {
      continue;
    }
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    std::error_code rm;
    if (fs::remove(it->path(), rm)) removed.push_back(it->path().string());
  }
  return removed;
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  const std::string host = host_name();
  stale_ = remove_stale(path_, host);
  std::string templ = fmt::format("{}.tmp-{}-{}-XXXXXX", path_, host, ::getpid());
  fd_ = ::mkstemp(templ.data());
  if (fd_ < 0)
    write_failed(path_, fmt::format("cannot create a file beside it: {}", std::strerror(errno)));
  tmp_ = std::move(templ);
  registered_ = register_temporary(tmp_.c_str());
  ::fchmod(fd_, 0644);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (registered_ >= 0) {
    g_temporaries[static_cast<std::size_t>(registered_)].store(nullptr);
    registered_ = -1;
  }
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!tmp_.empty() && !committed_) ::unlink(tmp_.c_str());
  tmp_.clear();
}

void AtomicFile::fail(const std::string& what) const { write_failed(path_, what); }

void AtomicFile::write(std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(std::strerror(n < 0 ? errno : ENOSPC));
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void AtomicFile::commit() {
  if (committed_ || fd_ < 0) throw std::logic_error("AtomicFile::commit: not open");
  try {
    if (::fsync(fd_) != 0) fail(std::strerror(errno));
    const int fd = std::exchange(fd_, -1);
    if (::close(fd) != 0) fail(std::strerror(errno));
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      fail(fmt::format("cannot rename the finished file into place: {}", std::strerror(errno)));
    }
  } catch (...) {
    discard();
    throw;
  }
  committed_ = true;
  discard();  // unregisters; the temporary's name is now the target's
  // The rename is durable once the directory is: best effort, the data already is.
  const std::filesystem::path p(path_);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() : ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::string intermediate_path(const std::string& target, const std::string& tag) {
  return fmt::format("{}.tmp-{}-{}-{}", target, host_name(), ::getpid(), tag);
}

void write_file_atomically(const std::string& path, std::string_view contents) {
  AtomicFile f(path);
  f.write(contents);
  f.commit();
}

void remove_temporaries_on_signal() noexcept {
  for (auto& entry : g_temporaries) {
    if (const char* tmp = entry.load()) ::unlink(tmp);
  }
}

}  // namespace mountscreen::io
