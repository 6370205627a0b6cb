#include "status_clients.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <limits>

namespace rapport::daemon {
namespace {

// Descriptors the rest of the daemon may open after the status server
// started: a camera reopening, the link's device, the recorder's files, the
// libraries' own.
constexpr long kFdMargin = 32;

long open_descriptors() {
  DIR* d = ::opendir("/proc/self/fd");
  if (!d) return -1;
  long n = 0;
  while (const dirent* e = ::readdir(d))
    if (e->d_name[0] != '.') ++n;
  ::closedir(d);
  return n - 1;  // the directory's own
}

}  // namespace

std::ptrdiff_t oldest_idle(const std::vector<Client>& clients, bool reserved_slot) {
  std::ptrdiff_t best = -1;
  for (std::size_t i = 0; i < clients.size(); ++i) {
    if (clients[i].reserved != reserved_slot || !clients[i].idle()) continue;
    if (best < 0 || clients[i].connected_ns < clients[static_cast<std::size_t>(best)].connected_ns)
      best = static_cast<std::ptrdiff_t>(i);
  }
  return best;
}

bool peer_is_owner(int fd) {
  ucred cred{};
  socklen_t len = sizeof cred;
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0 || len != sizeof cred) return false;
  return cred.uid == 0 || cred.uid == ::geteuid();
}

int clamp_to_fd_limit(int wanted, std::string& warning) {
  rlimit lim{};
  if (::getrlimit(RLIMIT_NOFILE, &lim) != 0 || lim.rlim_cur == RLIM_INFINITY) return wanted;
  const long open = open_descriptors();
  if (open < 0) return wanted;
  const long cur = static_cast<long>(std::min<rlim_t>(lim.rlim_cur, std::numeric_limits<int>::max()));
  // Each client is one descriptor; the reserve is one more.
  const long room = cur - open - kFdMargin - kReservedSlots - 1;
  if (room >= wanted) return wanted;
  const int allowed = static_cast<int>(std::max(1L, room));
  warning = "[status] max_clients " + std::to_string(wanted) + " lowered to " + std::to_string(allowed) +
            ": RLIMIT_NOFILE is " + std::to_string(cur) + " with " + std::to_string(open) +
            " descriptors open (raise LimitNOFILE= or ulimit -n)";
  return allowed;
}

FdReserve::~FdReserve() {
  if (fd_ >= 0) ::close(fd_);
}

bool FdReserve::refill() {
  if (fd_ < 0) fd_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  return fd_ >= 0;
}

bool FdReserve::take() {
  if (fd_ < 0) return false;
  ::close(fd_);
  fd_ = -1;
  return true;
}

}  // namespace rapport::daemon
