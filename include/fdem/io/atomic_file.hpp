// Files that are never half-written: a whole file is written to a temporary beside it and renamed
// into place; a row is appended with one write() and flushed, so a killed run leaves either the
// whole row or none of it.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace fdem::io {

/// Thrown when a file cannot be written; what() names the path and the system's reason.
class io_error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

inline std::string errno_text(const std::string& what, const std::string& path) {
  return "fdem: cannot " + what + " '" + path + "': " + std::strerror(errno);
}

/// Creates `dir` and its parents (like mkdir -p).
inline void make_directories(const std::string& dir) {
  if (dir.empty()) return;
  std::string partial;
  for (std::size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || dir[i] == '/') {
      if (!partial.empty() && ::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST)
        throw io_error(errno_text("create directory", partial));
    }
    if (i < dir.size()) partial += dir[i];
  }
}

/// Writes `content` to `path` atomically (temporary file, fsync, rename).
inline void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw io_error(errno_text("open", tmp));
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string msg = errno_text("write", tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw io_error(msg);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string msg = errno_text("flush", tmp);
    ::unlink(tmp.c_str());
    throw io_error(msg);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string msg = errno_text("rename into", path);
    ::unlink(tmp.c_str());
    throw io_error(msg);
  }
}

/// Appends one complete line (a newline is added if missing) with a single write and fsync.
/// With `header`, a new or empty file first gets the header line.
inline void append_line(const std::string& path, std::string line, const std::string& header = {}) {
  if (line.empty() || line.back() != '\n') line += '\n';
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw io_error(errno_text("open", path));
  struct stat st {};
  if (!header.empty() && ::fstat(fd, &st) == 0 && st.st_size == 0)
    line = header + (header.back() == '\n' ? "" : "\n") + line;
  const ssize_t n = ::write(fd, line.data(), line.size());
  const bool ok = n == static_cast<ssize_t>(line.size()) && ::fsync(fd) == 0;
  const std::string msg = ok ? "" : errno_text("append to", path);
  ::close(fd);
  if (!ok) throw io_error(msg);
}

} // namespace fdem::io
