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

void CanReceiver::emit(Message& m, int expected, int got, bool& open, const MessageSink& sink) {
  m.incomplete = got < expected;
  if (m.incomplete) ++counters_.incomplete;
  if (m.command == link::Command::Scores) m.scores.count = static_cast<std::uint8_t>(got);
  else m.summary.count = static_cast<std::uint8_t>(got);
  ++counters_.messages;
  open = false;
  sink(m);
}

void CanReceiver::feed(const can_frame& f, const MessageSink& sink) {
  if (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) return;
  const std::uint32_t id = f.can_id & CAN_SFF_MASK;
  if (id < base_ || id >= base_ + link::kCanFromController) return;  // not the robot's
  const std::uint32_t off = id - base_;
  const auto d = data_of(f);
  const auto malformed = [&] { ++counters_.malformed; };
  if (off == link::kCanFrameStart) {
    if (scores_open_) emit(scores_, scores_.scores.count, scores_got_, scores_open_, sink);
    std::uint8_t payload[link::kScoresHeaderBytes];
    if (d.size() != sizeof payload) return malformed();
    std::memcpy(payload, d.data(), sizeof payload);
    // The header alone, as a SCORES of no people, checks version and layout.
    std::uint8_t empty[link::kScoresHeaderBytes];
    std::memcpy(empty, payload, sizeof empty);
    empty[7] = 0;
    scores_ = Message{};
    scores_.command = link::Command::Scores;
    if (!link::decode(empty, scores_.scores) || payload[7] > hal::kMaxPeople) return malformed();
    scores_.scores.count = payload[7];
    scores_got_ = 0;
    scores_open_ = true;
    if (scores_.scores.count == 0) emit(scores_, 0, 0, scores_open_, sink);
    return;
  }
  if (off >= link::kCanPerson0 && off < link::kCanPerson0 + hal::kMaxPeople) {
    const int slot = static_cast<int>(off - link::kCanPerson0);
    if (!scores_open_ || slot != scores_got_ || d.size() != link::kScoresPersonBytes) return malformed();
    // A one-person SCORES around the record reuses the protocol's decoder.
    std::uint8_t one[link::kScoresHeaderBytes + link::kScoresPersonBytes] = {link::kVersion, 0, 0, 0, 0, 0, 0, 1};
    std::memcpy(one + link::kScoresHeaderBytes, d.data(), link::kScoresPersonBytes);
    link::Scores s;
    if (!link::decode(one, s)) return malformed();
    scores_.scores.person[scores_got_++] = s.person[0];
    if (scores_got_ == scores_.scores.count) emit(scores_, scores_.scores.count, scores_got_, scores_open_, sink);
    return;
  }
  if (off == link::kCanSummary) {
    if (summary_open_) emit(summary_, summary_.summary.count, summary_got_, summary_open_, sink);
    if (d.size() != link::kSummaryHeaderBytes) return malformed();
    std::uint8_t empty[link::kSummaryHeaderBytes];
    std::memcpy(empty, d.data(), sizeof empty);
    const std::uint8_t count = empty[5];
    empty[5] = 0;
    summary_ = Message{};
    summary_.command = link::Command::ActivitySummary;
    if (!link::decode(empty, summary_.summary) || count > link::kMaxSummaryPeople || count > empty[6])
      return malformed();
    summary_.summary.count = count;
    summary_got_ = 0;
    summary_open_ = true;
    if (count == 0) emit(summary_, 0, 0, summary_open_, sink);
    return;
  }
  if (off >= link::kCanSummaryPerson0 && off < link::kCanSummaryPerson0 + link::kMaxSummaryPeople) {
    const int slot = static_cast<int>(off - link::kCanSummaryPerson0);
    if (!summary_open_ || slot != summary_got_ || d.size() != link::kSummaryPersonBytes) return malformed();
    std::uint8_t one[link::kSummaryHeaderBytes + link::kSummaryPersonBytes] = {link::kVersion, 0, 0, 0, 0, 1, 1};
    std::memcpy(one + link::kSummaryHeaderBytes, d.data(), link::kSummaryPersonBytes);
    link::ActivitySummary s;
    if (!link::decode(one, s)) return malformed();
    summary_.summary.person[summary_got_++] = s.person[0];
    if (summary_got_ == summary_.summary.count)
      emit(summary_, summary_.summary.count, summary_got_, summary_open_, sink);
    return;
  }
  Message m;
  if (off == link::kCanHeartbeat) {
    // The CAN heartbeat keeps the counters' low bytes (PROTOCOL.md).
    if (d.size() != CAN_MAX_DLEN) return malformed();
    const std::uint8_t p[link::kHeartbeatBytes] = {d[0], d[1], d[2], d[3], d[4], d[5], d[6], 0, d[7], 0};
    if (!decode_message(static_cast<std::uint8_t>(link::Command::Heartbeat), p, m)) return malformed();
  } else if (off == link::kCanAck) {
    if (!decode_message(static_cast<std::uint8_t>(link::Command::Ack), d, m)) return malformed();
  } else {
    ++counters_.unknown;
    return;
  }
  ++counters_.messages;
  sink(m);
}

void CanReceiver::flush(const MessageSink& sink) {
  if (scores_open_) emit(scores_, scores_.scores.count, scores_got_, scores_open_, sink);
  if (summary_open_) emit(summary_, summary_.summary.count, summary_got_, summary_open_, sink);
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
  return Result<link::Request>::error("expected 'ping', 'activity start NAME|NUMBER' or 'activity stop'");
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
                                                                        : link::kCanActivityStop;
  return link::can_make_frame(base_id + off, {payload, n});
}

}  // namespace rapport::robot
