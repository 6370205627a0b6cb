// libFuzzer target: the robot link's receive side, as the serial and CAN
// links run it on what the controller sends. Built by run_fuzz.sh with
// clang++-14 -fsanitize=fuzzer,address,undefined. Beyond "no crash, no UB":
//   - the ARCOS decoder finds the same frames whatever the input's split,
//     and accounts for every byte (frame, garbage or pending);
//   - every message the decoder accepts decodes, and encodes back to the
//     same bytes; so does every request read from a CAN frame.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "rapport/drivers/link/arcos.hpp"
#include "rapport/drivers/link/can/can_layout.hpp"
#include "rapport/drivers/link/protocol.hpp"

namespace {

using namespace rapport::drivers::link;

struct Found {
  std::uint8_t command;
  std::vector<std::uint8_t> payload;
  bool operator==(const Found&) const = default;
};

void require(bool ok) {
  if (!ok) __builtin_trap();
}

template <typename M>
void round_trip(std::span<const std::uint8_t> payload) {
  M m;
  require(decode(payload, m));
  std::uint8_t again[kMaxPayload];
  const std::size_t n = encode(m, again);
  require(n == payload.size() && std::memcmp(again, payload.data(), n) == 0);
}

void check_message(std::uint8_t id, std::span<const std::uint8_t> payload) {
  switch (static_cast<Command>(id)) {
    case Command::Scores: round_trip<Scores>(payload); break;
    case Command::Heartbeat: round_trip<Heartbeat>(payload); break;
    case Command::ActivitySummary: round_trip<ActivitySummary>(payload); break;
    case Command::Ack: round_trip<Ack>(payload); break;
    case Command::Ping:
    case Command::ActivityStart:
    case Command::ActivityStop:
    case Command::Motion: {
      Request q;
      require(decode(static_cast<Command>(id), payload, q));
      std::uint8_t again[kMaxPayload];
      const std::size_t n = encode(q, again);
      require(n == payload.size() && std::memcmp(again, payload.data(), n) == 0);
      break;
    }
    default: break;  // an id the robot does not take: counted, not decoded
  }
}

std::vector<Found> decode_stream(std::span<const std::uint8_t> in, std::size_t split) {
  ArcosDecoder d;
  std::vector<Found> out;
  const auto accept = [](const ArcosFrame& f) { return well_formed(f.command, f.payload); };
  const auto take = [&](const ArcosFrame& f) {
    check_message(f.command, f.payload);
    out.push_back({f.command, {f.payload.begin(), f.payload.end()}});
  };
  d.feed(in.first(split), accept, take);
  d.feed(in.subspan(split), accept, take);
  const ArcosCounters& c = d.counters();
  require(c.bytes == in.size());
  require(c.frame_bytes + c.garbage_bytes + d.pending() == c.bytes);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> in(data, size);
  const std::vector<Found> whole = decode_stream(in, size);
  if (size > 0) {
    require(decode_stream(in, data[0] % (size + 1)) == whole);
    require(decode_stream(in, size / 2) == whole);
  }
  // The same bytes as CAN records (id, DLC, data), as the CAN link classifies them.
  for (std::size_t at = 0; at + 11 <= size; at += 11) {
    can_frame f{};
    f.can_id = static_cast<canid_t>(data[at] | data[at + 1] << 8 | (data[at + 2] & 0xE0u) << 24);
    f.can_dlc = static_cast<std::uint8_t>(data[at + 2] & 0x0F);
    std::memcpy(f.data, data + at + 3, CAN_MAX_DLEN);
    Request q;
    if (can_classify(f, 0x100, q) == CanRx::Request) {
      std::uint8_t again[kMaxPayload];
      const std::size_t n = encode(q, again);
      require(n == (f.can_dlc < CAN_MAX_DLEN ? f.can_dlc : CAN_MAX_DLEN) && std::memcmp(again, f.data, n) == 0);
    }
  }
  return 0;
}
