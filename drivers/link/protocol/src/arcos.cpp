#include "rapport/drivers/link/arcos.hpp"

#include <cstring>

namespace rapport::drivers::link {

std::uint16_t arcos_checksum(std::span<const std::uint8_t> bytes) noexcept {
  std::uint32_t c = 0;
  std::size_t i = 0;
  for (; i + 1 < bytes.size(); i += 2) c = (c + (static_cast<std::uint32_t>(bytes[i]) << 8 | bytes[i + 1])) & 0xFFFF;
  if (i < bytes.size()) c ^= bytes[i];
  return static_cast<std::uint16_t>(c);
}

std::size_t arcos_encode(std::uint8_t command, std::span<const std::uint8_t> payload,
                         std::span<std::uint8_t> out) noexcept {
  const std::size_t count = payload.size() + 3;
  if (count > kMaxCount || out.size() < count + 3) return 0;
  out[0] = kSync0;
  out[1] = kSync1;
  out[2] = static_cast<std::uint8_t>(count);
  out[3] = command;
  if (!payload.empty()) std::memcpy(&out[4], payload.data(), payload.size());
  const std::uint16_t sum = arcos_checksum(out.subspan(3, payload.size() + 1));
  out[4 + payload.size()] = static_cast<std::uint8_t>(sum >> 8);
  out[5 + payload.size()] = static_cast<std::uint8_t>(sum & 0xFF);
  return count + 3;
}

void ArcosDecoder::reset() noexcept {
  counters_.garbage_bytes += pending();  // keeps the byte invariant
  shared_ = false;
  state_ = State::Sync0;
  len_ = need_ = 0;
  replay_pos_ = replay_len_ = 0;
}

bool ArcosDecoder::step(std::uint8_t b) noexcept {
  switch (state_) {
    case State::Sync0:
      if (b == kSync0) {
        buf_[0] = b;
        len_ = 1;
        state_ = State::Sync1;
      } else {
        ++counters_.garbage_bytes;
      }
      return false;
    case State::Sync1:
      if (b == kSync1) {
        buf_[len_++] = b;
        state_ = State::Count;
      } else if (b == kSync0) {
        drop_first();  // the earlier 0xFA; this one may start the header
      } else {
        drop_first();
        ++counters_.garbage_bytes;
        len_ = 0;
        state_ = State::Sync0;
      }
      return false;
    case State::Count:
      buf_[len_++] = b;
      if (b < kMinCount || b > kMaxCount) {
        ++counters_.bad_count;
        reject();
        return false;
      }
      need_ = 3 + static_cast<std::size_t>(b);
      state_ = State::Body;
      return false;
    case State::Body: {
      buf_[len_++] = b;
      if (len_ < need_) return false;
      const std::uint16_t sum = static_cast<std::uint16_t>(buf_[need_ - 2] << 8 | buf_[need_ - 1]);
      if (arcos_checksum({buf_ + 3, need_ - 5}) != sum) {
        ++counters_.bad_checksum;
        reject();
        return false;
      }
      return true;
    }
  }
  return false;
}

// buf_ stays as it is, so frame() still shows it.
//
// A checksum whose low byte is 0xFA may be a frame cut short by one byte and
// the next header's first, so that byte also starts the hunt for a header:
// the next frame survives either way. It is counted once, in the frame.
void ArcosDecoder::commit() noexcept {
  ++counters_.frames;
  counters_.frame_bytes += len_ - (shared_ ? 1 : 0);
  shared_ = buf_[len_ - 1] == kSync0;
  len_ = shared_ ? 1 : 0;
  state_ = shared_ ? State::Sync1 : State::Sync0;
}

void ArcosDecoder::drop_first() noexcept {
  if (!shared_) ++counters_.garbage_bytes;
  shared_ = false;
}

// The candidate's first byte (its 0xFA) is garbage; the rest is rescanned
// ahead of the replay bytes still unread. A candidate that began inside the
// replay ends inside it or exhausts it, so the two together never exceed one
// frame.
void ArcosDecoder::reject() noexcept {
  drop_first();
  const std::size_t tail = len_ - 1;
  const std::size_t unread = replay_len_ - replay_pos_;
  std::memmove(replay_ + tail, replay_ + replay_pos_, unread);
  std::memcpy(replay_, buf_ + 1, tail);
  replay_pos_ = 0;
  replay_len_ = tail + unread;
  len_ = 0;
  state_ = State::Sync0;
}

}  // namespace rapport::drivers::link
