// An exclusive advisory lock held for a scope (POSIX flock on a lock file beside the guarded
// one): a second process - or a second holder in this one - that asks for it while it is held is
// refused at once with a message naming the file and the holder's pid, never made to interleave
// its writes. The lock file stays (removing it while others may open it would race); the kernel
// releases the lock when the holder exits, however it exits.
#pragma once

#include "fdem/io/atomic_file.hpp"

#include <cerrno>
#include <fcntl.h>
#include <string>
#include <sys/file.h>
#include <unistd.h>

namespace fdem::io {

/// Holds an exclusive lock on `lock_path` from construction to destruction.
class file_lock {
public:
  /// Takes the lock or throws io_error naming `what` (the guarded file) and the holder's pid.
  file_lock(const std::string& lock_path, const std::string& what) : path_(lock_path) {
    fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw io_error(errno_text("open the lock file", lock_path));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      char buf[32] = {};
      const std::string pid = ::pread(fd_, buf, sizeof buf - 1, 0) > 0 ? buf : "";
      const std::string holder = pid.empty() ? "" : " (pid " + pid.substr(0, pid.find('\n')) + ")";
      ::close(fd_);
      if (err == EWOULDBLOCK)
        throw io_error("fdem: " + what + " is in use by another process" + holder +
                       ", which holds the lock '" + lock_path +
                       "': wait for it to finish, or write to another file");
      errno = err;
      throw io_error(errno_text("lock", lock_path));
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, pid.data(), pid.size(), 0);
  }
  ~file_lock() {
    if (fd_ >= 0) {
      (void)!::ftruncate(fd_, 0);
      ::close(fd_); // closing the descriptor releases the lock
    }
  }
  file_lock(const file_lock&) = delete;
  file_lock& operator=(const file_lock&) = delete;
  const std::string& path() const { return path_; }

private:
  std::string path_;
  int fd_ = -1;
};

} // namespace fdem::io
