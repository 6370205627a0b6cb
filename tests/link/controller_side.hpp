// The controller's side of a serial link in tests: a pseudo-terminal whose
// slave the link opens (through a symlink, so the "device" can vanish and
// come back), and a decoder of the line written from drivers/link/PROTOCOL.md,
// not from the driver's code.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace rapport::test {

using Bytes = std::vector<std::uint8_t>;
using Clock = std::chrono::steady_clock;

struct Msg {
  std::uint8_t id;
  Bytes payload;
  Clock::time_point at;  // when the test read its last byte
  std::int64_t wall_ms;  // the same, CLOCK_REALTIME ms (SCORES' capture times are)
};

inline std::uint16_t spec_checksum(const Bytes& b, std::size_t from, std::size_t to) {
  unsigned sum = 0;
  std::size_t i = from;
  for (; i + 1 < to; i += 2) sum = (sum + (b[i] * 256u + b[i + 1])) % 65536u;
  if (i < to) sum ^= b[i];
  return static_cast<std::uint16_t>(sum);
}

inline Bytes spec_frame(std::uint8_t id, const Bytes& payload) {
  // Built byte by byte: GCC 12 misreads an insert into a 4-byte vector (-Warray-bounds).
  Bytes f;
  f.reserve(payload.size() + 6);
  for (const std::uint8_t b :
       {std::uint8_t{0xFA}, std::uint8_t{0xFB}, static_cast<std::uint8_t>(payload.size() + 3), id})
    f.push_back(b);
  for (const std::uint8_t b : payload) f.push_back(b);
  const std::uint16_t sum = spec_checksum(f, 3, f.size());
  f.push_back(static_cast<std::uint8_t>(sum >> 8));
  f.push_back(static_cast<std::uint8_t>(sum & 0xFF));
  return f;
}

inline unsigned le16(const Bytes& b, std::size_t i) { return b[i] | b[i + 1] << 8; }
inline std::uint32_t le32(const Bytes& b, std::size_t i) {
  return le16(b, i) | static_cast<std::uint32_t>(le16(b, i + 2)) << 16;
}

class Pty {
 public:
  Pty() { reopen(); }
  ~Pty() {
    close_master();
    std::error_code ec;
    std::filesystem::remove(link_, ec);
  }
  void reopen() {
    buf_.clear();
    master_ = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    EXPECT_GE(master_, 0);
    // Not inherited by a daemon the test starts: closing it must hang the line up.
    EXPECT_EQ(fcntl(master_, F_SETFD, FD_CLOEXEC), 0);
    EXPECT_EQ(grantpt(master_), 0);
    EXPECT_EQ(unlockpt(master_), 0);
    char name[64] = {};
    EXPECT_EQ(ptsname_r(master_, name, sizeof name), 0);
    slave_ = name;
    // The driver opens a stable name, as udev's /dev/serial/by-id links are.
    std::error_code ec;
    std::filesystem::remove(link_, ec);
    std::filesystem::create_symlink(slave_, link_);
  }
  void close_master() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }
  const std::string& device() const { return link_; }
  void write(const Bytes& b) { ASSERT_EQ(::write(master_, b.data(), b.size()), static_cast<ssize_t>(b.size())); }
  // As much as the line takes now (the master is non-blocking).
  std::size_t write_some(const std::uint8_t* b, std::size_t n) {
    const ssize_t w = ::write(master_, b, n);
    return w > 0 ? static_cast<std::size_t>(w) : 0;
  }

  // Everything the line carries until `until` or `want` messages. Any byte
  // that is not part of a well-formed frame is a failure: the robot's side
  // never sends garbage.
  std::vector<Msg> read(Clock::duration for_at_most, std::size_t want = SIZE_MAX) {
    std::vector<Msg> out;
    const auto until = Clock::now() + for_at_most;
    while (out.size() < want && Clock::now() < until) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 5) <= 0) continue;
      std::uint8_t buf[512];
      const ssize_t n = ::read(master_, buf, sizeof buf);
      if (n <= 0) continue;
      buf_.insert(buf_.end(), buf, buf + n);
      total_bytes_ += static_cast<std::size_t>(n);
      while (buf_.size() >= 3 && buf_.size() >= 3u + buf_[2]) {
        EXPECT_EQ(buf_[0], 0xFA);
        EXPECT_EQ(buf_[1], 0xFB);
        const std::size_t len = 3u + buf_[2];
        EXPECT_EQ(spec_checksum(buf_, 3, len - 2), buf_[len - 2] * 256u + buf_[len - 1]);
        const auto wall =
            std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
                .count();
        out.push_back({buf_[3], Bytes(buf_.begin() + 4, buf_.begin() + static_cast<long>(len) - 2), Clock::now(),
                       static_cast<std::int64_t>(wall)});
        buf_.erase(buf_.begin(), buf_.begin() + static_cast<long>(len));
      }
    }
    return out;
  }
  // read(), appended to `got`; returns how many messages came.
  std::size_t read_into(std::vector<Msg>& got, Clock::duration for_at_most) {
    auto more = read(for_at_most);
    got.insert(got.end(), more.begin(), more.end());
    return more.size();
  }
  std::size_t total_bytes() const { return total_bytes_; }

 private:
  int master_ = -1;
  std::string slave_;
  static inline int instances_ = 0;
  std::string link_ = (std::filesystem::temp_directory_path() /
                       ("rapport-pty-" + std::to_string(getpid()) + "-" + std::to_string(instances_++)))
                          .string();
  Bytes buf_;
  std::size_t total_bytes_ = 0;
};

inline std::vector<Msg> only(const std::vector<Msg>& all, std::uint8_t id) {
  std::vector<Msg> out;
  for (const Msg& m : all)
    if (m.id == id) out.push_back(m);
  return out;
}

constexpr std::uint8_t kHeartbeat = 0x20, kScores = 0x21, kSummary = 0x22, kAck = 0x23;
constexpr std::uint8_t kPing = 0x30, kStart = 0x31, kStop = 0x32, kMotion = 0x33;

}  // namespace rapport::test
