// The robot link's messages: the single source of truth for their ids,
// layouts and scales (after chrony's candm.h), shared by every link driver
// (serial, CAN) and by whatever decodes them. drivers/link/PROTOCOL.md is the
// prose of this header; a change here is a change there.
//
// A message is a command id and a payload. The payload always starts with
// kVersion; multi-byte integers are little-endian, as in ARCOS' own
// arguments. Encoding and decoding never allocate: they write into and read
// from caller-provided bytes.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>

#include "rapport/hal/robot_link.hpp"

namespace rapport::drivers::link {

inline constexpr std::uint8_t kVersion = 1;

enum class Command : std::uint8_t {
  // robot -> controller
  Heartbeat = 0x20,
  Scores = 0x21,
  ActivitySummary = 0x22,
  Ack = 0x23,
  // controller -> robot
  Ping = 0x30,
  ActivityStart = 0x31,
  ActivityStop = 0x32,
  Motion = 0x33,
};

// ---- Scales ---------------------------------------------------------------
// A unit value in [0, 1] (interest, human response, attention demand, GHR) is
// one byte: round(x * kUnitScale), 0..250; 251..254 are never sent.
inline constexpr float kUnitScale = 250.f;
inline constexpr std::uint8_t kUnknownU8 = 255;            // a unit value not measured (yet)
inline constexpr std::uint8_t kUnknownNibble = 0x0F;       // engagement state / head motion not known
inline constexpr std::uint16_t kUnknownDistance = 0xFFFF;  // distance in mm; saturates at 0xFFFE
inline constexpr float kAngleStepDeg = 0.5f;               // angle: int8 in 0.5 deg, saturates at +-63.5 deg
inline constexpr std::int8_t kUnknownAngle = -128;

inline std::uint8_t unit_to_wire(float x) noexcept {
  if (!std::isfinite(x)) return kUnknownU8;
  const float c = x < 0.f ? 0.f : (x > 1.f ? 1.f : x);
  return static_cast<std::uint8_t>(std::lround(c * kUnitScale));
}
inline float unit_from_wire(std::uint8_t v) noexcept { return v > 250 ? NAN : static_cast<float>(v) / kUnitScale; }
inline std::uint16_t distance_to_wire(float m) noexcept {
  if (!std::isfinite(m) || m <= 0.f) return kUnknownDistance;
  const long mm = std::lround(m * 1000.f);
  return static_cast<std::uint16_t>(mm > 0xFFFE ? 0xFFFE : mm);
}
inline std::int8_t angle_to_wire(float deg) noexcept {
  if (!std::isfinite(deg)) return kUnknownAngle;
  const long v = std::lround(deg / kAngleStepDeg);
  return static_cast<std::int8_t>(v > 127 ? 127 : (v < -127 ? -127 : v));
}

// ---- Messages ---------------------------------------------------------------
// SCORES, once per processed frame. Sequence and capture time are truncated
// (the HEARTBEAT carries the full sequence): 16 bits of the frame's sequence,
// 32 bits of its capture time in ms of CLOCK_REALTIME.
struct ScoresPerson {
  std::uint8_t id = 0;  // the track id, mod 256
  std::uint8_t interest = kUnknownU8;
  std::uint8_t human_response = kUnknownU8;
  std::uint8_t attention_demand = kUnknownU8;
  std::uint8_t engagement = kUnknownNibble;   // high nibble of the state byte
  std::uint8_t head_motion = kUnknownNibble;  // low nibble
  std::uint16_t distance_mm = kUnknownDistance;
  std::int8_t angle = kUnknownAngle;  // kAngleStepDeg units, + to the right
};
struct Scores {
  std::uint16_t sequence = 0;
  std::uint32_t capture_ms = 0;
  std::uint8_t count = 0;  // <= hal::kMaxPeople
  ScoresPerson person[hal::kMaxPeople]{};
};
inline constexpr std::size_t kScoresHeaderBytes = 8;  // version, sequence, capture_ms, count
inline constexpr std::size_t kScoresPersonBytes = 8;

// Daemon state as the heartbeat reports it.
enum class LinkDaemonState : std::uint8_t {
  Starting = 0,  // no frame published since the link opened
  Running = 1,   // a frame within the last kStallNs
  Stalled = 2,   // none for kStallNs: the pipeline is not producing
  Stopping = 3,  // the link is closing (daemon stop or reopen)
};
inline constexpr std::int64_t kStallNs = 1'000'000'000;
inline constexpr std::int64_t kHeartbeatPeriodNs = 500'000'000;  // 2 Hz, ARCOS' own pulse

struct Heartbeat {
  LinkDaemonState state = LinkDaemonState::Starting;
  std::uint32_t last_sequence = 0;  // low 32 bits of the last frame's sequence
  std::uint16_t dropped = 0;        // SCORES not sent (decimated, tx full), mod 65536
  std::uint16_t rx_errors = 0;      // controller bytes/messages rejected, mod 65536
};
inline constexpr std::size_t kHeartbeatBytes = 10;

// Sent when an activity stops: per person the HR statistics (unit scale),
// the people with the most frames first. The mean has 16 bits so that the
// controller's GHR = mean x samples stays within samples x 8e-6 of the
// daemon's (Eq. 5.8-5.9).
inline constexpr int kMaxSummaryPeople = hal::kMaxSummaryPeople;
inline constexpr double kFineUnitScale = 65534.0;  // u16 unit values: 0..65534; 65535 unknown
inline constexpr std::uint16_t kUnknownU16 = 0xFFFF;
struct SummaryPerson {
  std::uint8_t id = 0;
  std::uint16_t samples = 0;  // frames the person was reported in, saturates at 65535
  std::uint16_t mean = kUnknownU16;
  std::uint8_t sd = kUnknownU8, max = kUnknownU8, min = kUnknownU8;
};
struct ActivitySummary {
  std::uint16_t activity = 0;     // the number it was started with, or kActivityByName
  std::uint16_t duration_ds = 0;  // tenths of a second, saturates at 65535
  std::uint8_t count = 0;         // <= kMaxSummaryPeople
  std::uint8_t total = 0;         // people in the activity, listed or not, saturates at 255
  SummaryPerson person[kMaxSummaryPeople]{};
};
inline constexpr std::size_t kSummaryHeaderBytes = 7;
inline constexpr std::size_t kSummaryPersonBytes = 8;

inline std::uint16_t fine_unit_to_wire(double x) noexcept {
  if (!std::isfinite(x)) return kUnknownU16;
  const double c = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
  return static_cast<std::uint16_t>(std::lround(c * kFineUnitScale));
}
inline double fine_unit_from_wire(std::uint16_t v) noexcept {
  return v > 65534 ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>(v) / kFineUnitScale;
}

// Controller -> robot. `tag` is the controller's, echoed in the ACK.
inline constexpr std::size_t kMaxActivityName = hal::kMaxRequestName;
inline constexpr std::uint16_t kActivityByName = hal::kActivityByName;
struct Request {
  Command command = Command::Ping;
  std::uint8_t tag = 0;
  // ACTIVITY_START only: a number, or kActivityByName and a name.
  std::uint16_t activity = kActivityByName;
  std::uint8_t name_len = 0;
  char name[kMaxActivityName] = {};
  // MOTION only: the robot moves (turns, drives), or it stopped.
  bool moving = false;
};
// MOTION's `moving` byte; any other value is malformed.
inline constexpr std::uint8_t kMotionStopped = 0, kMotionMoving = 1;
inline constexpr std::size_t kMotionBytes = 3;  // version, tag, moving

enum class AckResult : std::uint8_t {
  Ok = 0,       // done (a ping, a start, a motion taken; a stop, whose ACTIVITY_SUMMARY follows)
  Refused = 1,  // understood, not possible now: already running, none running, a bad name
  Busy = 2,     // not taken, the daemon's request queue is full: ask again
};
struct Ack {
  Command command = Command::Ping;  // the request acknowledged
  std::uint8_t tag = 0;
  AckResult result = AckResult::Ok;
};
inline constexpr std::size_t kAckBytes = 4;

// The largest payload of any message (ACTIVITY_SUMMARY with every person).
inline constexpr std::size_t kMaxPayload = kSummaryHeaderBytes + kMaxSummaryPeople * kSummaryPersonBytes;

// ---- Little-endian cursor ---------------------------------------------------
class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) noexcept : out_(out) {}
  void u8(std::uint8_t v) noexcept {
    if (n_ < out_.size()) out_[n_] = v;
    ++n_;
  }
  void u16(std::uint16_t v) noexcept { u8(v & 0xFF), u8(v >> 8); }
  void u32(std::uint32_t v) noexcept { u16(v & 0xFFFF), u16(v >> 16); }
  // Bytes written, or 0 when `out` was too small.
  std::size_t size() const noexcept { return n_ <= out_.size() ? n_ : 0; }

 private:
  std::span<std::uint8_t> out_;
  std::size_t n_ = 0;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) noexcept : in_(in) {}
  std::uint8_t u8() noexcept { return n_ < in_.size() ? in_[n_++] : (n_++, 0); }
  std::uint16_t u16() noexcept {
    const std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (u8() << 8));
  }
  std::uint32_t u32() noexcept {
    const std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16);
  }
  // Every byte read, none missing and none left over.
  bool exact() const noexcept { return n_ == in_.size(); }
  bool left(std::size_t n) const noexcept { return n_ + n <= in_.size(); }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t n_ = 0;
};

// ---- Encoders: the payload's size, 0 when `out` is too small -----------------
inline std::size_t encode(const Scores& s, std::span<std::uint8_t> out) noexcept {
  Writer w(out);
  const int n = s.count > hal::kMaxPeople ? hal::kMaxPeople : s.count;
  w.u8(kVersion), w.u16(s.sequence), w.u32(s.capture_ms), w.u8(static_cast<std::uint8_t>(n));
  for (int i = 0; i < n; ++i) {
    const ScoresPerson& p = s.person[i];
    w.u8(p.id), w.u8(p.interest), w.u8(p.human_response), w.u8(p.attention_demand);
    w.u8(static_cast<std::uint8_t>((p.engagement & 0x0F) << 4 | (p.head_motion & 0x0F)));
    w.u16(p.distance_mm), w.u8(static_cast<std::uint8_t>(p.angle));
  }
  return w.size();
}

inline std::size_t encode(const Heartbeat& h, std::span<std::uint8_t> out) noexcept {
  Writer w(out);
  w.u8(kVersion), w.u8(static_cast<std::uint8_t>(h.state)), w.u32(h.last_sequence), w.u16(h.dropped),
      w.u16(h.rx_errors);
  return w.size();
}

inline std::size_t encode(const ActivitySummary& a, std::span<std::uint8_t> out) noexcept {
  Writer w(out);
  const int n = a.count > kMaxSummaryPeople ? kMaxSummaryPeople : a.count;
  w.u8(kVersion), w.u16(a.activity), w.u16(a.duration_ds), w.u8(static_cast<std::uint8_t>(n)), w.u8(a.total);
  for (int i = 0; i < n; ++i) {
    const SummaryPerson& p = a.person[i];
    w.u8(p.id), w.u16(p.samples), w.u16(p.mean), w.u8(p.sd), w.u8(p.max), w.u8(p.min);
  }
  return w.size();
}

inline std::size_t encode(const Ack& a, std::span<std::uint8_t> out) noexcept {
  Writer w(out);
  w.u8(kVersion), w.u8(static_cast<std::uint8_t>(a.command)), w.u8(a.tag), w.u8(static_cast<std::uint8_t>(a.result));
  return w.size();
}

// PING / ACTIVITY_STOP: version, tag. ACTIVITY_START: version, tag, number
// (u16), name length (0..16), the name's bytes. MOTION: version, tag,
// moving (0 or 1).
inline std::size_t encode(const Request& r, std::span<std::uint8_t> out) noexcept {
  Writer w(out);
  w.u8(kVersion), w.u8(r.tag);
  if (r.command == Command::ActivityStart) {
    const std::uint8_t n = r.name_len > kMaxActivityName ? kMaxActivityName : r.name_len;
    w.u16(r.activity), w.u8(n);
    for (std::uint8_t i = 0; i < n; ++i) w.u8(static_cast<std::uint8_t>(r.name[i]));
  }
  if (r.command == Command::Motion) w.u8(r.moving ? kMotionMoving : kMotionStopped);
  return w.size();
}

// ---- Decoders: false on a wrong version or length ---------------------------
inline bool decode(std::span<const std::uint8_t> in, Scores& s) noexcept {
  Reader r(in);
  if (r.u8() != kVersion) return false;
  s.sequence = r.u16(), s.capture_ms = r.u32(), s.count = r.u8();
  if (s.count > hal::kMaxPeople || in.size() != kScoresHeaderBytes + s.count * kScoresPersonBytes) return false;
  for (int i = 0; i < s.count; ++i) {
    ScoresPerson& p = s.person[i];
    p.id = r.u8(), p.interest = r.u8(), p.human_response = r.u8(), p.attention_demand = r.u8();
    const std::uint8_t state = r.u8();
    p.engagement = state >> 4, p.head_motion = state & 0x0F;
    p.distance_mm = r.u16(), p.angle = static_cast<std::int8_t>(r.u8());
  }
  return r.exact();
}

inline bool decode(std::span<const std::uint8_t> in, Heartbeat& h) noexcept {
  Reader r(in);
  if (r.u8() != kVersion) return false;
  const std::uint8_t state = r.u8();
  h.state = static_cast<LinkDaemonState>(state);
  h.last_sequence = r.u32(), h.dropped = r.u16(), h.rx_errors = r.u16();
  return state <= static_cast<std::uint8_t>(LinkDaemonState::Stopping) && r.exact();
}

inline bool decode(std::span<const std::uint8_t> in, ActivitySummary& a) noexcept {
  Reader r(in);
  if (r.u8() != kVersion) return false;
  a.activity = r.u16(), a.duration_ds = r.u16(), a.count = r.u8(), a.total = r.u8();
  if (a.count > kMaxSummaryPeople || a.count > a.total ||
      in.size() != kSummaryHeaderBytes + a.count * kSummaryPersonBytes)
    return false;
  for (int i = 0; i < a.count; ++i) {
    SummaryPerson& p = a.person[i];
    p.id = r.u8(), p.samples = r.u16(), p.mean = r.u16(), p.sd = r.u8(), p.max = r.u8(), p.min = r.u8();
  }
  return r.exact();
}

inline bool decode(std::span<const std::uint8_t> in, Ack& a) noexcept {
  Reader r(in);
  if (r.u8() != kVersion) return false;
  a.command = static_cast<Command>(r.u8()), a.tag = r.u8(), a.result = static_cast<AckResult>(r.u8());
  return r.exact();
}

// Whether `c` is a controller's request (the robot takes it).
constexpr bool is_request(Command c) noexcept {
  return c == Command::Ping || c == Command::ActivityStart || c == Command::ActivityStop || c == Command::Motion;
}

// A controller request of command `c`; false for any other command.
inline bool decode(Command c, std::span<const std::uint8_t> in, Request& q) noexcept {
  if (!is_request(c)) return false;
  Reader r(in);
  if (r.u8() != kVersion) return false;
  q = Request{};
  q.command = c, q.tag = r.u8();
  if (c == Command::ActivityStart) {
    q.activity = r.u16(), q.name_len = r.u8();
    if (q.name_len > kMaxActivityName || !r.left(q.name_len)) return false;
    for (std::uint8_t i = 0; i < q.name_len; ++i) q.name[i] = static_cast<char>(r.u8());
  }
  if (c == Command::Motion) {
    // Exactly 0 or 1, so that a corrupted byte is not taken for "moving".
    const std::uint8_t m = r.u8();
    if (m != kMotionStopped && m != kMotionMoving) return false;
    q.moving = m == kMotionMoving;
  }
  return r.exact();
}

// Whether a frame's payload is a well-formed message of `command`: the
// decoder's `accept` (rapport/drivers/link/arcos.hpp), so a malformed frame
// is rescanned rather than taken. An id this version does not know is not
// judged here (the receiver counts it as unknown).
inline bool well_formed(std::uint8_t command, std::span<const std::uint8_t> payload) noexcept {
  switch (static_cast<Command>(command)) {
    case Command::Scores: {
      Scores s;
      return decode(payload, s);
    }
    case Command::Heartbeat: {
      Heartbeat h;
      return decode(payload, h);
    }
    case Command::ActivitySummary: {
      ActivitySummary a;
      return decode(payload, a);
    }
    case Command::Ack: {
      Ack a;
      return decode(payload, a);
    }
    case Command::Ping:
    case Command::ActivityStart:
    case Command::ActivityStop:
    case Command::Motion: {
      Request q;
      return decode(static_cast<Command>(command), payload, q);
    }
  }
  return true;
}

// ---- From what the pipeline reports -----------------------------------------
// The engagement state goes as its hal::Engagement code (UNKNOWN as 0, the
// level not yet known, distinct from 15, no value), head motion as its
// hal::HeadGesture code.
inline Scores to_scores(const hal::LinkFrame& f) noexcept {
  Scores s;
  s.sequence = static_cast<std::uint16_t>(f.sequence);
  s.capture_ms = static_cast<std::uint32_t>(static_cast<std::uint64_t>(f.capture_wall_ns / 1'000'000));
  const auto people = f.people.view();
  s.count = static_cast<std::uint8_t>(people.size());
  for (std::size_t i = 0; i < people.size(); ++i) {
    const hal::Person& p = people[i];
    ScoresPerson& w = s.person[i];
    w.id = static_cast<std::uint8_t>(p.id);
    w.interest = unit_to_wire(p.interest);
    w.human_response = unit_to_wire(p.human_response);
    w.attention_demand = unit_to_wire(p.attention_demand);
    w.engagement = static_cast<std::uint8_t>(p.engagement);
    if (p.head_motion != hal::kNotAnalysed) w.head_motion = static_cast<std::uint8_t>(p.head_motion & 0x0F);
    w.distance_mm = distance_to_wire(p.distance_m);
    w.angle = angle_to_wire(p.angle_deg);
  }
  return s;
}

inline ActivitySummary to_wire(const hal::ActivitySummary& a) noexcept {
  ActivitySummary w;
  w.activity = a.number;
  const double ds = std::isfinite(a.duration_s) ? std::round(a.duration_s * 10.0) : 0.0;
  w.duration_ds = static_cast<std::uint16_t>(ds < 0.0 ? 0.0 : (ds > 65535.0 ? 65535.0 : ds));
  const int n = a.count < 0 ? 0 : (a.count > kMaxSummaryPeople ? kMaxSummaryPeople : a.count);
  w.count = static_cast<std::uint8_t>(n);
  w.total = static_cast<std::uint8_t>(a.people_total < n ? n : (a.people_total > 255 ? 255 : a.people_total));
  for (int i = 0; i < n; ++i) {
    const hal::ActivityPersonSummary& p = a.person[i];
    SummaryPerson& q = w.person[i];
    q.id = static_cast<std::uint8_t>(p.id);
    q.samples = static_cast<std::uint16_t>(p.frames < 0 ? 0 : (p.frames > 65535 ? 65535 : p.frames));
    q.mean = fine_unit_to_wire(p.mean);
    q.sd = unit_to_wire(static_cast<float>(p.sd));
    q.max = unit_to_wire(static_cast<float>(p.max));
    q.min = unit_to_wire(static_cast<float>(p.min));
  }
  return w;
}

// An ACTIVITY_START, ACTIVITY_STOP or MOTION as the daemon takes it; false
// for a ping (the link's own to answer).
inline bool to_activity_request(const Request& q, hal::ActivityRequest& out) noexcept {
  using Kind = hal::ActivityRequest::Kind;
  out = hal::ActivityRequest{};
  switch (q.command) {
    case Command::ActivityStart: out.kind = Kind::Start; break;
    case Command::ActivityStop: out.kind = Kind::Stop; break;
    case Command::Motion: out.kind = Kind::Motion; break;
    default: return false;
  }
  out.tag = q.tag;
  out.number = q.activity;
  out.name_len = q.name_len > kMaxActivityName ? static_cast<std::uint8_t>(kMaxActivityName) : q.name_len;
  std::memcpy(out.name, q.name, out.name_len);
  out.moving = q.moving;
  return true;
}

// The wire's result and request as the daemon names them (to_ack's inverse).
inline hal::RequestResult to_result(AckResult a) noexcept {
  return a == AckResult::Ok ? hal::RequestResult::Done
                            : (a == AckResult::Refused ? hal::RequestResult::Refused : hal::RequestResult::Busy);
}
inline hal::LinkAck::Request to_request(Command c) noexcept {
  switch (c) {
    case Command::ActivityStart: return hal::LinkAck::Request::ActivityStart;
    case Command::ActivityStop: return hal::LinkAck::Request::ActivityStop;
    case Command::Motion: return hal::LinkAck::Request::Motion;
    default: return hal::LinkAck::Request::Ping;
  }
}

inline Command to_command(hal::ActivityRequest::Kind k) noexcept {
  switch (k) {
    case hal::ActivityRequest::Kind::Start: return Command::ActivityStart;
    case hal::ActivityRequest::Kind::Stop: return Command::ActivityStop;
    case hal::ActivityRequest::Kind::Motion: return Command::Motion;
  }
  return Command::ActivityStop;
}

inline Ack to_ack(const hal::ActivityRequest& r, hal::RequestResult result) noexcept {
  const Command c = to_command(r.kind);
  const AckResult a = result == hal::RequestResult::Done      ? AckResult::Ok
                      : result == hal::RequestResult::Refused ? AckResult::Refused
                                                              : AckResult::Busy;
  return {c, r.tag, a};
}

}  // namespace rapport::drivers::link
