// The controller's side of a CAN link in tests: the link's socket is one end
// of a socketpair(AF_UNIX, SOCK_SEQPACKET) carrying struct can_frame records
// (a record per send, as on a CAN_RAW socket), the test holds the other. A
// reopen makes a fresh pair; the bus can be "away" so that open() fails.
#pragma once

#include <linux/can.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <vector>

#include "rapport/drivers/link/can/can_link.hpp"

namespace rapport::test {

using Clock = std::chrono::steady_clock;

// Little-endian fields of a frame, read as PROTOCOL.md's "CAN framing" says.
inline unsigned le16(const can_frame& f, int i) { return f.data[i] | f.data[i + 1] << 8; }
inline std::uint32_t le32(const can_frame& f, int i) {
  return le16(f, i) | static_cast<std::uint32_t>(le16(f, i + 2)) << 16;
}
inline can_frame frame_of(std::uint32_t id, std::vector<std::uint8_t> data) {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = static_cast<std::uint8_t>(data.size());
  // An empty vector's data() may be null, which memcpy must not get.
  if (!data.empty()) std::memcpy(f.data, data.data(), data.size() < 8 ? data.size() : 8);
  return f;
}

class CanBus {
 public:
  CanBus() = default;
  ~CanBus() { close_peer(); }
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  // The seam the link opens through. Runs on the link's thread.
  drivers::link::CanOpener opener() {
    return [this](const drivers::link::CanOptions&) -> Result<int> {
      if (away_.load()) return Result<int>::error("test bus: away");
      int sv[2];
      if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0) return Result<int>::error("socketpair");
      std::lock_guard lock(mutex_);
      if (peer_ >= 0) ::close(peer_);
      peer_ = sv[1];
      ++opens_;
      return sv[0];
    };
  }

  void set_away(bool away) { away_.store(away); }
  int opens() {
    std::lock_guard lock(mutex_);
    return opens_;
  }
  void close_peer() {
    std::lock_guard lock(mutex_);
    if (peer_ >= 0) ::close(peer_);
    peer_ = -1;
  }
  // Shrinks the peer's receive buffer, so the link's sends fill it quickly.
  void shrink() {
    std::lock_guard lock(mutex_);
    const int bytes = 4096;
    EXPECT_EQ(setsockopt(peer_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes), 0);
  }

  void write(const can_frame& f) {
    std::lock_guard lock(mutex_);
    ASSERT_EQ(::send(peer_, &f, sizeof f, MSG_NOSIGNAL), static_cast<ssize_t>(sizeof f));
  }
  void write_bytes(const void* p, std::size_t n) {
    std::lock_guard lock(mutex_);
    ASSERT_EQ(::send(peer_, p, n, MSG_NOSIGNAL), static_cast<ssize_t>(n));
  }

  // Every record that arrives within `wait` of the last one (or of the call).
  std::vector<can_frame> read(Clock::duration wait) {
    std::vector<can_frame> got;
    for (;;) {
      int fd = -1;
      {
        std::lock_guard lock(mutex_);
        fd = peer_;
      }
      if (fd < 0) return got;
      pollfd p{fd, POLLIN, 0};
      const int ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(wait).count());
      if (::poll(&p, 1, ms) <= 0 || !(p.revents & POLLIN)) return got;
      can_frame f{};
      const ssize_t n = ::recv(fd, &f, sizeof f, MSG_DONTWAIT);
      if (n <= 0) return got;
      EXPECT_EQ(n, static_cast<ssize_t>(sizeof f));
      got.push_back(f);
    }
  }

 private:
  std::mutex mutex_;
  int peer_ = -1;
  int opens_ = 0;
  std::atomic<bool> away_{false};
};

inline std::vector<can_frame> with_id(const std::vector<can_frame>& v, std::uint32_t id) {
  std::vector<can_frame> out;
  for (const can_frame& f : v)
    if (f.can_id == id) out.push_back(f);
  return out;
}

}  // namespace rapport::test
