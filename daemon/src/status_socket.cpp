#include "status_socket.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <systemd/sd-daemon.h>

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <system_error>

namespace rapport::daemon {

namespace {

std::string errno_text(int e) { return std::error_code(e, std::system_category()).message(); }

Status sys_error(const std::string& what, int e) { return Status::error(what + ": " + errno_text(e)); }

bool set_nonblocking_cloexec(int fd) {
  const int fl = fcntl(fd, F_GETFL);
  if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0) return false;
  const int fdfl = fcntl(fd, F_GETFD);
  return fdfl >= 0 && fcntl(fd, F_SETFD, fdfl | FD_CLOEXEC) >= 0;
}

Status mkdir_parents(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos || slash == 0) return Status::ok();
  const std::string dir = path.substr(0, slash);
  for (std::size_t pos = 1; pos <= dir.size(); ++pos) {
    if (pos != dir.size() && dir[pos] != '/') continue;
    const std::string part = dir.substr(0, pos);
    if (::mkdir(part.c_str(), 0755) != 0 && errno != EEXIST) return sys_error("cannot create directory " + part, errno);
  }
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return sys_error("cannot stat " + dir, errno);
  if (!S_ISDIR(st.st_mode)) return Status::error(dir + " is not a directory");
  return Status::ok();
}

sockaddr_un unix_address(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.data(), path.size());  // length checked by the caller
  return addr;
}

}  // namespace

Status adopt_activated_socket(std::string& path, ListenSocket& out) {
  const int n = sd_listen_fds(0);
  if (n < 0) return sys_error("sd_listen_fds", -n);
  int any = -1;
  for (int fd = SD_LISTEN_FDS_START; fd < SD_LISTEN_FDS_START + n; ++fd) {
    if (!path.empty() && sd_is_socket_unix(fd, SOCK_STREAM, 1, path.c_str(), 0) > 0) {
      any = fd;
      break;
    }
    if (any < 0 && sd_is_socket_unix(fd, SOCK_STREAM, 1, nullptr, 0) > 0) any = fd;
  }
  if (any < 0) return Status::ok();  // nothing for us: bind as usual
  if (!set_nonblocking_cloexec(any)) return sys_error("cannot configure activated socket", errno);
  out.fd = any;
  out.activated = true;
  // Report the path systemd really bound, which may differ from the configured one.
  sockaddr_un bound{};
  socklen_t len = sizeof bound;
  if (::getsockname(any, reinterpret_cast<sockaddr*>(&bound), &len) == 0 && len > offsetof(sockaddr_un, sun_path) &&
      bound.sun_path[0] != '\0')
    path.assign(bound.sun_path, ::strnlen(bound.sun_path, sizeof bound.sun_path));
  return Status::ok();
}

Status check_socket_path(const std::string& path) {
  if (path.empty()) return Status::error("no path configured");
  if (path.size() >= sizeof(sockaddr_un::sun_path))
    return Status::error("path too long for a Unix socket (" + std::to_string(path.size()) + " bytes, max " +
                         std::to_string(sizeof(sockaddr_un::sun_path) - 1) + "): " + path);
  // The parent, or the nearest part of it that exists, must be a directory
  // (the missing rest is created at start-up).
  std::string dir = path.substr(0, path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/'));
  for (;;) {
    if (dir.empty()) break;
    struct stat st {};
    if (::stat(dir.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode)) return Status::error(dir + " is not a directory (in " + path + ")");
      break;
    }
    if (errno != ENOENT) return sys_error("cannot stat " + dir, errno);
    const auto slash = dir.find_last_of('/');
    dir = slash == std::string::npos ? std::string() : dir.substr(0, slash);
  }
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISSOCK(st.st_mode))
    return Status::error(path + " exists and is not a socket");
  return Status::ok();
}

Status bind_socket_path(const std::string& path, unsigned mode_bits, ListenSocket& out) {
  if (Status s = check_socket_path(path); !s) return Status::error("status socket: " + s.message());
  if (Status s = mkdir_parents(path); !s) return s;

  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) return Status::error(path + " exists and is not a socket; not touching it");
    // A live daemon answers connect(); a dead one leaves a file that refuses.
    const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (probe < 0) return sys_error("socket", errno);
    const sockaddr_un addr = unix_address(path);
    const int rc = ::connect(probe, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
    const int e = errno;
    ::close(probe);
    if (rc == 0) return Status::error("another process is already listening on " + path);
    if (e != ECONNREFUSED && e != ENOENT) return sys_error("cannot probe existing socket " + path, e);
    if (e == ECONNREFUSED && ::unlink(path.c_str()) != 0 && errno != ENOENT)
      return sys_error("cannot remove stale socket " + path, errno);
  } else if (errno != ENOENT) {
    return sys_error("cannot stat " + path, errno);
  }

  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return sys_error("socket", errno);
  // bind() creates the file with the socket inode's mode minus the umask, so
  // restrict it before bind (never more open than asked, even briefly), then
  // set the exact mode whatever the umask was, without following a symlink:
  // should the path be swapped for a link between bind and here, the call
  // fails instead of changing the mode of whatever the link names. No
  // umask() call: it is process-wide and other threads may be creating files.
  const auto mode = static_cast<mode_t>(mode_bits & 07777);
  (void)::fchmod(fd, mode);
  const sockaddr_un addr = unix_address(path);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(fd);
    return sys_error("cannot bind " + path, e);
  }
  out.created_file = true;
  if (::fchmodat(AT_FDCWD, path.c_str(), mode, AT_SYMLINK_NOFOLLOW) != 0 || ::lstat(path.c_str(), &st) != 0 ||
      !S_ISSOCK(st.st_mode) || ::listen(fd, 64) != 0) {
    const int e = errno;
    ::close(fd);
    ::unlink(path.c_str());
    out.created_file = false;
    return sys_error("cannot set up " + path, e);
  }
  out.file_dev = st.st_dev;
  out.file_ino = st.st_ino;
  out.fd = fd;
  return Status::ok();
}

void close_listen_socket(ListenSocket& s, const std::string& path) {
  if (s.fd >= 0) ::close(s.fd);
  s.fd = -1;
  if (s.created_file) {
    struct stat st {};
    if (::lstat(path.c_str(), &st) == 0 && st.st_dev == s.file_dev && st.st_ino == s.file_ino) ::unlink(path.c_str());
    s.created_file = false;
  }
}

}  // namespace rapport::daemon
