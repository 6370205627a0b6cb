// The last ACK a link driver sent, for hal::RobotLink::last_ack(): written
// by the link thread, read by any (STATUS), so it is one atomic word: the
// request, tag and result in the low 24 bits, the time in ms above them.
#pragma once

#include <atomic>
#include <cstdint>

#include "rapport/drivers/link/protocol.hpp"
#include "rapport/hal/clock.hpp"
#include "rapport/hal/robot_link.hpp"

namespace rapport::drivers::link {

class LastAck {
 public:
  void record(const Ack& a) noexcept {
    const auto request = static_cast<std::uint8_t>(to_request(a.command));
    const auto result = static_cast<std::uint8_t>(to_result(a.result));
    const auto ms = static_cast<std::uint64_t>(hal::mono_ns() / 1'000'000);
    // relaxed: a status value; the word is whole, whatever a reader sees.
    word_.store(ms << 24 | std::uint64_t{request} << 16 | std::uint64_t{a.tag} << 8 | result,
                std::memory_order_relaxed);
  }
  bool read(hal::LinkAck& out) const noexcept {
    const std::uint64_t w = word_.load(std::memory_order_relaxed);
    if (w == 0) return false;
    out.request = static_cast<hal::LinkAck::Request>((w >> 16) & 0xFF);
    out.tag = static_cast<std::uint8_t>((w >> 8) & 0xFF);
    out.result = static_cast<hal::RequestResult>(w & 0xFF);
    out.sent_mono_ns = static_cast<std::int64_t>(w >> 24) * 1'000'000;
    return true;
  }

 private:
  std::atomic<std::uint64_t> word_{0};
};

}  // namespace rapport::drivers::link
