// The status server's clients and who may take a slot (daemon/PROTOCOL.md,
// "Clients and slots"). Internal to the status server.
//
// Monitoring must stay possible whatever other clients do: a client that
// never asks for anything is closed after `idle_timeout_s`, and sooner, the
// oldest of them, when a newcomer finds every slot taken; the daemon's own
// user (and root) has reserved slots beyond max_clients; and when the
// process runs out of file descriptors a reserve descriptor lets the server
// accept, answer and close the connection instead of spinning on it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rapport/daemon/status_server.hpp"
#include "status_request.hpp"

namespace rapport::daemon {

struct Client {
  int fd = -1;
  std::string in;   // bytes not yet parsed into requests
  std::string out;  // bytes not yet sent start at out_off
  std::size_t out_off = 0;
  RequestScanner scanner;       // where requests end in `in`
  bool eof = false;             // peer shut down its write side: flush, then close
  bool eof_terminated = false;  // a final newline was added to `in` after EOF
  bool dead = false;
  bool watch = false;
  double max_hz = 0.0;  // 0: every frame
  bool rate_armed = false;
  std::int64_t next_due_ns = 0;
  std::int64_t last_sent_ns = 0;
  std::uint64_t dropped = 0;
  std::int64_t connected_ns = 0;  // CLOCK_MONOTONIC
  bool asked = false;             // sent a request (or any bytes)
  bool owner = false;             // the peer is root or the daemon's own user (SO_PEERCRED)
  bool reserved = false;          // admitted to a reserved slot

  std::size_t pending() const { return out.size() - out_off; }
  // Holds a slot without using it: connected, silent, not watching.
  bool idle() const { return !asked && !watch && in.empty() && !dead; }
  void compact() {
    if (out_off == out.size()) {
      out.clear();
      out_off = 0;
    } else if (out_off > out.size() / 2) {
      out.erase(0, out_off);
      out_off = 0;
    }
  }
};

// The idle client in a regular (or a reserved) slot connected longest ago,
// the one a newcomer replaces when every slot is taken; -1 when none is idle.
std::ptrdiff_t oldest_idle(const std::vector<Client>& clients, bool reserved_slot);

// True when the peer of a connected Unix socket runs as root or as us.
bool peer_is_owner(int fd);

// max_clients as RLIMIT_NOFILE allows it: the descriptors open now, a margin
// for the rest of the daemon (camera, link reopening, files) and the
// reserved slots stay free. Sets `warning` when it had to lower `wanted`.
int clamp_to_fd_limit(int wanted, std::string& warning);

// One descriptor held back (on /dev/null) for the moment the process has
// none left: accept() then fails with EMFILE and the pending connection
// would wake poll() forever. take() frees it so the connection can be
// accepted, told why and closed; refill() takes it back.
class FdReserve {
 public:
  FdReserve() = default;
  ~FdReserve();
  FdReserve(const FdReserve&) = delete;
  FdReserve& operator=(const FdReserve&) = delete;

  bool refill();  // false when no descriptor could be had
  bool take();    // false when none was held
  bool held() const noexcept { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace rapport::daemon
