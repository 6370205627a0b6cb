// ARCOS-style framing, as PeopleBot's controller speaks it on its serial
// port, written from the format's description (not from ARIA):
//
//   0xFA 0xFB | count | command | payload... | checksum (2 bytes, high first)
//
// `count` is the number of bytes after it, checksum included (3..kMaxCount).
// The checksum sums the bytes from the command on as big-endian pairs,
// modulo 2^16; an odd last byte is XORed into the low byte.
//
// The streaming decoder takes bytes as they come, in any split: it hunts for
// the header, and after a bad count or a bad checksum rescans the rejected
// candidate from its second byte, so a good frame hidden behind garbage or a
// truncated frame is still found. Nothing allocates.
//
// The framing has no end marker: a frame whose checksum is right may still
// have taken bytes that were not its own. The caller's `accept` judges the
// message (its length and version for its command); a frame it refuses is
// rescanned like a bad checksum, which gives the next frame its header back.
// A frame that lost only its last byte passes when the next byte equals it
// (1 in 256; its command and payload are then the sender's own); when that
// byte is 0xFA it also starts the next header (see commit()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace rapport::drivers::link {

inline constexpr std::uint8_t kSync0 = 0xFA;
inline constexpr std::uint8_t kSync1 = 0xFB;
inline constexpr std::size_t kMinCount = 3;       // command + checksum
inline constexpr std::size_t kMaxCount = 200;     // ARCOS' own packet limit
inline constexpr std::size_t kFrameOverhead = 6;  // header, count, command, checksum
inline constexpr std::size_t kMaxFrame = 3 + kMaxCount;

std::uint16_t arcos_checksum(std::span<const std::uint8_t> bytes) noexcept;

// Writes one frame into `out`; its size, or 0 when the payload is too long
// for a count byte or `out` too small.
std::size_t arcos_encode(std::uint8_t command, std::span<const std::uint8_t> payload,
                         std::span<std::uint8_t> out) noexcept;

struct ArcosFrame {
  std::uint8_t command = 0;
  std::span<const std::uint8_t> payload;  // valid until the decoder's next byte
};

// Every byte fed ends up in exactly one of frame_bytes, garbage_bytes or
// pending(): the invariant the tests check.
struct ArcosCounters {
  std::uint64_t bytes = 0;          // fed
  std::uint64_t frames = 0;         // accepted
  std::uint64_t frame_bytes = 0;    // in accepted frames
  std::uint64_t garbage_bytes = 0;  // skipped while hunting for a header
  std::uint64_t bad_count = 0;      // a count below kMinCount or above kMaxCount
  std::uint64_t bad_checksum = 0;
  std::uint64_t bad_message = 0;  // checksum right, refused by `accept`
};

class ArcosDecoder {
 public:
  // Calls on_frame(const ArcosFrame&) for every frame with a right checksum
  // that accept(const ArcosFrame&) takes, in order.
  template <typename A, typename F>
  void feed(std::span<const std::uint8_t> in, A&& accept, F&& on_frame) {
    std::size_t i = 0;
    for (;;) {
      std::uint8_t b = 0;
      if (replay_pos_ < replay_len_) {
        b = replay_[replay_pos_++];
      } else if (i < in.size()) {
        b = in[i++];
        ++counters_.bytes;
      } else {
        break;
      }
      if (!step(b)) continue;
      if (accept(frame())) {
        commit();
        on_frame(frame());
      } else {
        ++counters_.bad_message;
        reject();
      }
    }
  }
  template <typename F>
  void feed(std::span<const std::uint8_t> in, F&& on_frame) {
    feed(
        in, [](const ArcosFrame&) { return true; }, on_frame);
  }

  const ArcosCounters& counters() const noexcept { return counters_; }
  // Bytes held: a partial frame, or a rejected one's tail not yet rescanned.
  std::size_t pending() const noexcept { return len_ - (shared_ ? 1 : 0) + (replay_len_ - replay_pos_); }
  void reset() noexcept;  // drops what is pending (a reopened line); keeps counters

 private:
  enum class State : std::uint8_t { Sync0, Sync1, Count, Body };
  bool step(std::uint8_t b) noexcept;  // true: buf_ holds a frame with a right checksum
  void commit() noexcept;              // takes it
  void reject() noexcept;              // rescans it from its second byte
  void drop_first() noexcept;          // buf_[0] is no header: garbage, unless shared
  ArcosFrame frame() const noexcept { return {buf_[3], {buf_ + 4, need_ - 6}}; }

  State state_ = State::Sync0;
  std::uint8_t buf_[kMaxFrame] = {};
  std::size_t len_ = 0, need_ = 0;
  bool shared_ = false;  // buf_[0] is the last frame's last byte (see commit())
  // A rejected candidate's bytes after its first, fed again before new input.
  std::uint8_t replay_[kMaxFrame] = {};
  std::size_t replay_pos_ = 0, replay_len_ = 0;
  ArcosCounters counters_;
};

}  // namespace rapport::drivers::link
