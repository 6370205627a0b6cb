#include "controller.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>

#include "rapport/drivers/link/can/can_layout.hpp"

namespace rapport::robot {

namespace {

bool decode_message(std::uint8_t id, std::span<const std::uint8_t> payload, Message& m) {
  m = Message{};
  m.command = static_cast<link::Command>(id);
  switch (m.command) {
    case link::Command::Scores: return link::decode(payload, m.scores);
    case link::Command::Heartbeat: return link::decode(payload, m.heartbeat);
    case link::Command::ActivitySummary: return link::decode(payload, m.summary);
    case link::Command::Ack: return link::decode(payload, m.ack);
    default: return false;
  }
}

// A CAN frame's data, for the protocol's decoders.
std::span<const std::uint8_t> data_of(const can_frame& f) {
  return {f.data, std::min<std::size_t>(f.can_dlc, CAN_MAX_DLEN)};
}

}  // namespace

void SerialReceiver::feed(std::span<const std::uint8_t> bytes, const MessageSink& sink) {
  decoder_.feed(
      bytes, [](const link::ArcosFrame& f) { return link::well_formed(f.command, f.payload); },
      [&](const link::ArcosFrame& f) {
        Message m;
        if (!decode_message(f.command, f.payload, m)) {
          ++counters_.unknown;  // well_formed() passed it: an id we do not take (or the controller's own)
          return;
        }
        ++counters_.messages;
        sink(m);
      });
}

CanReceiver::CanReceiver(std::uint32_t base_id)
    // The count bytes: SCORES offset 7, ACTIVITY_SUMMARY offset 5 (drivers/link/PROTOCOL.md).
    : base_(base_id),
      scores_{link::Command::Scores,    link::kCanFrameStart,     link::kCanPerson0,
              link::kScoresHeaderBytes, link::kScoresPersonBytes, 7,
              hal::kMaxPeople},
      summary_{link::Command::ActivitySummary, link::kCanSummary,         link::kCanSummaryPerson0,
               link::kSummaryHeaderBytes,      link::kSummaryPersonBytes, 5,
               link::kMaxSummaryPeople} {}

void CanReceiver::finish(Assembly& a, const MessageSink& sink) {
  a.open = false;
  // What came is the message: fewer records than announced say so.
  a.payload[a.count_at] = static_cast<std::uint8_t>(a.got);
  Message m;
  if (!decode_message(static_cast<std::uint8_t>(a.command), {a.payload, a.len}, m)) {
    ++counters_.malformed;
    return;
  }
  m.incomplete = a.got < a.expected;
  if (m.incomplete) ++counters_.incomplete;
  ++counters_.messages;
  sink(m);
}

bool CanReceiver::assemble(Assembly& a, std::uint32_t offset, std::span<const std::uint8_t> data,
                           const MessageSink& sink) {
  if (offset == a.header_offset) {
    if (a.open) finish(a, sink);  // the next header came first
    if (data.size() != a.header_bytes || data[0] != link::kVersion || data[a.count_at] > a.max_records) {
      ++counters_.malformed;
      return true;
    }
    std::memcpy(a.payload, data.data(), a.header_bytes);
    a.len = a.header_bytes;
    a.expected = data[a.count_at];
    a.got = 0;
    a.open = true;
    if (a.expected == 0) finish(a, sink);
    return true;
  }
  if (offset < a.first_record_offset || offset >= a.first_record_offset + static_cast<std::uint32_t>(a.max_records))
    return false;
  // Records arrive in slot order; one out of order or for no header is not ours to place.
  if (!a.open || static_cast<int>(offset - a.first_record_offset) != a.got || data.size() != a.record_bytes) {
    ++counters_.malformed;
    return true;
  }
  std::memcpy(a.payload + a.len, data.data(), a.record_bytes);
  a.len += a.record_bytes;
  if (++a.got == a.expected) finish(a, sink);
  return true;
}

void CanReceiver::feed(const can_frame& f, const MessageSink& sink) {
  if (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) return;
  const std::uint32_t id = f.can_id & CAN_SFF_MASK;
  if (id < base_ || id >= base_ + link::kCanFromController) return;  // not the robot's
  const std::uint32_t off = id - base_;
  const auto d = data_of(f);
  if (assemble(scores_, off, d, sink) || assemble(summary_, off, d, sink)) return;
  Message m;
  bool ok = false;
  if (off == link::kCanHeartbeat) {
    // The CAN heartbeat keeps the counters' low bytes (PROTOCOL.md).
    if (d.size() == CAN_MAX_DLEN) {
      const std::uint8_t p[link::kHeartbeatBytes] = {d[0], d[1], d[2], d[3], d[4], d[5], d[6], 0, d[7], 0};
      ok = decode_message(static_cast<std::uint8_t>(link::Command::Heartbeat), p, m);
    }
  } else if (off == link::kCanAck) {
    ok = decode_message(static_cast<std::uint8_t>(link::Command::Ack), d, m);
  } else {
    ++counters_.unknown;
    return;
  }
  if (!ok) {
    ++counters_.malformed;
    return;
  }
  ++counters_.messages;
  sink(m);
}

void CanReceiver::flush(const MessageSink& sink) {
  for (Assembly* a : {&scores_, &summary_})
    if (a->open) finish(*a, sink);
}

Result<link::Request> parse_request(const std::vector<std::string>& words, std::uint8_t tag) {
  link::Request r;
  r.tag = tag;
  if (words.size() == 1 && words[0] == "ping") {
    r.command = link::Command::Ping;
    return r;
  }
  if (words.size() == 2 && words[0] == "activity" && words[1] == "stop") {
    r.command = link::Command::ActivityStop;
    return r;
  }
  if (words.size() == 2 && words[0] == "motion" && (words[1] == "start" || words[1] == "stop")) {
    r.command = link::Command::Motion;
    r.moving = words[1] == "start";
    return r;
  }
  if (words.size() == 3 && words[0] == "activity" && words[1] == "start") {
    r.command = link::Command::ActivityStart;
    const std::string& what = words[2];
    unsigned number = 0;
    const auto [end, ec] = std::from_chars(what.data(), what.data() + what.size(), number);
    if (ec == std::errc() && end == what.data() + what.size()) {
      if (number >= link::kActivityByName)
        return Result<link::Request>::error("activity number " + what + ": at most " +
                                            std::to_string(link::kActivityByName - 1));
      r.activity = static_cast<std::uint16_t>(number);
      return r;
    }
    if (what.empty() || what.size() > link::kMaxActivityName)
      return Result<link::Request>::error("activity name '" + what + "': 1 to " +
                                          std::to_string(link::kMaxActivityName) + " characters");
    for (const char c : what)
      if (c < 0x21 || c > 0x7E)
        return Result<link::Request>::error("activity name '" + what + "': printable ASCII, no spaces");
    r.activity = link::kActivityByName;
    r.name_len = static_cast<std::uint8_t>(what.size());
    std::memcpy(r.name, what.data(), what.size());
    return r;
  }
  return Result<link::Request>::error(
      "expected 'ping', 'activity start NAME|NUMBER', 'activity stop' or 'motion start|stop'");
}

std::vector<std::uint8_t> serial_frame(const link::Request& r) {
  std::uint8_t payload[link::kMaxPayload];
  const std::size_t n = link::encode(r, payload);
  std::vector<std::uint8_t> out(link::kMaxFrame);
  out.resize(link::arcos_encode(static_cast<std::uint8_t>(r.command), {payload, n}, out));
  return out;
}

Result<can_frame> can_request_frame(const link::Request& r, std::uint32_t base_id) {
  if (r.command == link::Command::ActivityStart && r.name_len > link::kCanMaxActivityName)
    return Result<can_frame>::error("a name longer than " + std::to_string(link::kCanMaxActivityName) +
                                    " bytes does not fit a CAN frame: start the activity by number");
  std::uint8_t payload[link::kMaxPayload];
  const std::size_t n = link::encode(r, payload);
  const std::uint32_t off = r.command == link::Command::Ping            ? link::kCanPing
                            : r.command == link::Command::ActivityStart ? link::kCanActivityStart
                            : r.command == link::Command::Motion        ? link::kCanMotion
                                                                        : link::kCanActivityStop;
  return link::can_make_frame(base_id + off, {payload, n});
}

}  // namespace rapport::robot
