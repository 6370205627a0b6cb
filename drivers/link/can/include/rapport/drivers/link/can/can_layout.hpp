// The robot link's messages (rapport/drivers/link/protocol.hpp) on classic
// CAN: which 11-bit id carries what, and the 8-byte frames built from the
// protocol's own encoders, so scales and byte layouts stay defined once.
// config/rapport.dbc is this layout for CAN tools; drivers/link/PROTOCOL.md
// ("CAN framing") its prose. kCanMessages lists every frame and signal the
// DBC must hold; Can.LayoutMatchesTheShippedDbc checks one against the other.
#pragma once

#include <linux/can.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>

#include "rapport/drivers/link/protocol.hpp"

namespace rapport::drivers::link {

// Id offsets from [link.can] base_id. base_id + 0x00..0x0F go to the
// controller, base_id + 0x10..0x1F come from it. A base that is a multiple of
// kCanIdSpan makes the controller's half one kernel filter (id & 0x7F0).
inline constexpr std::uint32_t kCanFrameStart = 0x00;  // SCORES header
inline constexpr std::uint32_t kCanPerson0 = 0x01;     // SCORES person i: kCanPerson0 + i
inline constexpr std::uint32_t kCanHeartbeat = 0x05;
inline constexpr std::uint32_t kCanAck = 0x06;
inline constexpr std::uint32_t kCanSummary = 0x07;         // ACTIVITY_SUMMARY header
inline constexpr std::uint32_t kCanSummaryPerson0 = 0x08;  // its person i: kCanSummaryPerson0 + i
inline constexpr std::uint32_t kCanFromController = 0x10;
inline constexpr std::uint32_t kCanPing = 0x10;
inline constexpr std::uint32_t kCanActivityStart = 0x11;
inline constexpr std::uint32_t kCanActivityStop = 0x12;
inline constexpr std::uint32_t kCanMotion = 0x13;
inline constexpr std::uint32_t kCanIdSpan = 0x20;
inline constexpr std::uint32_t kCanMaxBaseId = CAN_SFF_MASK + 1 - kCanIdSpan;  // 0x7E0
inline constexpr std::uint32_t kCanDefaultBaseId = 0x300;                      // the DBC's ids
static_assert(kCanPerson0 + hal::kMaxPeople <= kCanHeartbeat);
static_assert(kCanSummaryPerson0 + kMaxSummaryPeople <= kCanFromController);

// ACTIVITY_START keeps the protocol's payload, so a name must fit the frame.
inline constexpr std::size_t kCanMaxActivityName = CAN_MAX_DLEN - 5;

// ---- The layout as the DBC describes it -----------------------------------------
struct CanSignalSpec {
  std::string_view name;
  int start_bit;  // Intel (little-endian) bit numbering
  int bits;
  bool is_signed;
  double factor;
  std::string_view unit;
};
struct CanMessageSpec {
  std::string_view name;
  std::uint32_t offset;  // from base_id
  int dlc;
  bool to_controller;
  std::span<const CanSignalSpec> signals;
};

inline constexpr double kCanUnitFactor = 1.0 / static_cast<double>(kUnitScale);
inline constexpr double kCanAngleFactor = static_cast<double>(kAngleStepDeg);
inline constexpr double kCanFineUnitFactor = 1.0 / kFineUnitScale;

inline constexpr CanSignalSpec kCanFrameStartSignals[] = {
    {"Version", 0, 8, false, 1.0, ""},
    {"Sequence", 8, 16, false, 1.0, ""},
    {"CaptureTime", 24, 32, false, 1.0, "ms"},
    {"Count", 56, 8, false, 1.0, ""},
};
inline constexpr CanSignalSpec kCanPersonSignals[] = {
    {"Id", 0, 8, false, 1.0, ""},
    {"Interest", 8, 8, false, kCanUnitFactor, ""},
    {"HumanResponse", 16, 8, false, kCanUnitFactor, ""},
    {"AttentionDemand", 24, 8, false, kCanUnitFactor, ""},
    {"HeadMotion", 32, 4, false, 1.0, ""},
    {"Engagement", 36, 4, false, 1.0, ""},
    {"Distance", 40, 16, false, 1.0, "mm"},
    {"Angle", 56, 8, true, kCanAngleFactor, "deg"},
};
inline constexpr CanSignalSpec kCanHeartbeatSignals[] = {
    {"Version", 0, 8, false, 1.0, ""},  {"State", 8, 8, false, 1.0, ""},     {"LastSequence", 16, 32, false, 1.0, ""},
    {"Dropped", 48, 8, false, 1.0, ""}, {"RxErrors", 56, 8, false, 1.0, ""},
};
inline constexpr CanSignalSpec kCanAckSignals[] = {
    {"Version", 0, 8, false, 1.0, ""},
    {"Request", 8, 8, false, 1.0, ""},
    {"Tag", 16, 8, false, 1.0, ""},
    {"Result", 24, 8, false, 1.0, ""},
};
inline constexpr CanSignalSpec kCanTagSignals[] = {
    {"Version", 0, 8, false, 1.0, ""},
    {"Tag", 8, 8, false, 1.0, ""},
};
inline constexpr CanSignalSpec kCanActivityStartSignals[] = {
    {"Version", 0, 8, false, 1.0, ""},     {"Tag", 8, 8, false, 1.0, ""},    {"Number", 16, 16, false, 1.0, ""},
    {"NameLength", 32, 8, false, 1.0, ""}, {"Name0", 40, 8, false, 1.0, ""}, {"Name1", 48, 8, false, 1.0, ""},
    {"Name2", 56, 8, false, 1.0, ""},
};
inline constexpr CanSignalSpec kCanMotionSignals[] = {
    {"Version", 0, 8, false, 1.0, ""},
    {"Tag", 8, 8, false, 1.0, ""},
    {"Moving", 16, 8, false, 1.0, ""},
};
inline constexpr CanSignalSpec kCanSummarySignals[] = {
    {"Version", 0, 8, false, 1.0, ""}, {"Activity", 8, 16, false, 1.0, ""}, {"Duration", 24, 16, false, 0.1, "s"},
    {"Count", 40, 8, false, 1.0, ""},  {"Total", 48, 8, false, 1.0, ""},
};
inline constexpr CanSignalSpec kCanSummaryPersonSignals[] = {
    {"Id", 0, 8, false, 1.0, ""},
    {"Samples", 8, 16, false, 1.0, ""},
    {"Mean", 24, 16, false, kCanFineUnitFactor, ""},
    {"Sd", 40, 8, false, kCanUnitFactor, ""},
    {"Max", 48, 8, false, kCanUnitFactor, ""},
    {"Min", 56, 8, false, kCanUnitFactor, ""},
};
inline constexpr CanMessageSpec kCanMessages[] = {
    {"RAPPORT_FRAME_START", kCanFrameStart, 8, true, kCanFrameStartSignals},
    {"RAPPORT_PERSON_0", kCanPerson0 + 0, 8, true, kCanPersonSignals},
    {"RAPPORT_PERSON_1", kCanPerson0 + 1, 8, true, kCanPersonSignals},
    {"RAPPORT_PERSON_2", kCanPerson0 + 2, 8, true, kCanPersonSignals},
    {"RAPPORT_PERSON_3", kCanPerson0 + 3, 8, true, kCanPersonSignals},
    {"RAPPORT_HEARTBEAT", kCanHeartbeat, 8, true, kCanHeartbeatSignals},
    {"RAPPORT_ACK", kCanAck, static_cast<int>(kAckBytes), true, kCanAckSignals},
    {"RAPPORT_SUMMARY", kCanSummary, static_cast<int>(kSummaryHeaderBytes), true, kCanSummarySignals},
    {"RAPPORT_SUMMARY_PERSON_0", kCanSummaryPerson0 + 0, 8, true, kCanSummaryPersonSignals},
    {"RAPPORT_SUMMARY_PERSON_1", kCanSummaryPerson0 + 1, 8, true, kCanSummaryPersonSignals},
    {"RAPPORT_SUMMARY_PERSON_2", kCanSummaryPerson0 + 2, 8, true, kCanSummaryPersonSignals},
    {"RAPPORT_SUMMARY_PERSON_3", kCanSummaryPerson0 + 3, 8, true, kCanSummaryPersonSignals},
    {"RAPPORT_SUMMARY_PERSON_4", kCanSummaryPerson0 + 4, 8, true, kCanSummaryPersonSignals},
    {"RAPPORT_SUMMARY_PERSON_5", kCanSummaryPerson0 + 5, 8, true, kCanSummaryPersonSignals},
    {"RAPPORT_SUMMARY_PERSON_6", kCanSummaryPerson0 + 6, 8, true, kCanSummaryPersonSignals},
    {"RAPPORT_SUMMARY_PERSON_7", kCanSummaryPerson0 + 7, 8, true, kCanSummaryPersonSignals},
    {"RAPPORT_PING", kCanPing, 2, false, kCanTagSignals},
    // The longest: a name of kCanMaxActivityName bytes.
    {"RAPPORT_ACTIVITY_START", kCanActivityStart, CAN_MAX_DLEN, false, kCanActivityStartSignals},
    {"RAPPORT_ACTIVITY_STOP", kCanActivityStop, 2, false, kCanTagSignals},
    {"RAPPORT_MOTION", kCanMotion, static_cast<int>(kMotionBytes), false, kCanMotionSignals},
};

// ---- Frames ---------------------------------------------------------------------
inline can_frame can_make_frame(std::uint32_t id, std::span<const std::uint8_t> data) noexcept {
  can_frame f{};
  f.can_id = id & CAN_SFF_MASK;
  const std::size_t n = data.size() < CAN_MAX_DLEN ? data.size() : CAN_MAX_DLEN;
  f.can_dlc = static_cast<std::uint8_t>(n);
  std::memcpy(f.data, data.data(), n);
  return f;
}

// A message of a header and records, one frame each: the header frame at
// `header_id`, record i at `first_record_id` + i (the slot in the id, so a
// lost frame shows as a missing slot). Returns the frames written to `out`.
inline std::size_t can_split(std::span<const std::uint8_t> payload, std::size_t header_bytes, std::size_t record_bytes,
                             std::uint32_t header_id, std::uint32_t first_record_id,
                             std::span<can_frame> out) noexcept {
  if (payload.size() < header_bytes || out.empty()) return 0;
  const std::size_t records = std::min((payload.size() - header_bytes) / record_bytes, out.size() - 1);
  out[0] = can_make_frame(header_id, payload.first(header_bytes));
  for (std::size_t i = 0; i < records; ++i)
    out[1 + i] = can_make_frame(first_record_id + static_cast<std::uint32_t>(i),
                                payload.subspan(header_bytes + i * record_bytes, record_bytes));
  return 1 + records;
}

// The SCORES of one frame: the header (the payload's first 8 bytes) and one
// frame per person (the payload's person records, 8 bytes each). Returns
// 1 + count, the frames written to `out`.
inline std::size_t can_encode(const Scores& s, std::uint32_t base,
                              std::span<can_frame, 1 + hal::kMaxPeople> out) noexcept {
  static_assert(kScoresHeaderBytes == CAN_MAX_DLEN && kScoresPersonBytes == CAN_MAX_DLEN);
  std::uint8_t payload[kScoresHeaderBytes + hal::kMaxPeople * kScoresPersonBytes];
  return can_split({payload, encode(s, payload)}, kScoresHeaderBytes, kScoresPersonBytes, base + kCanFrameStart,
                   base + kCanPerson0, out);
}

// The protocol's 10-byte HEARTBEAT less the counters' high bytes: version,
// state, sequence (u32), dropped mod 256, rejected input mod 256.
inline can_frame can_encode(const Heartbeat& h, std::uint32_t base) noexcept {
  std::uint8_t p[kHeartbeatBytes];
  (void)encode(h, p);
  const std::uint8_t d[CAN_MAX_DLEN] = {p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[8]};
  return can_make_frame(base + kCanHeartbeat, d);
}

inline can_frame can_encode(const Ack& a, std::uint32_t base) noexcept {
  std::uint8_t p[kAckBytes];
  return can_make_frame(base + kCanAck, {p, encode(a, p)});
}

// An ACTIVITY_SUMMARY: the header (the payload's first kSummaryHeaderBytes)
// and one frame per listed person (its 8-byte record). Returns 1 + count.
inline std::size_t can_encode(const ActivitySummary& a, std::uint32_t base,
                              std::span<can_frame, 1 + kMaxSummaryPeople> out) noexcept {
  static_assert(kSummaryHeaderBytes <= CAN_MAX_DLEN && kSummaryPersonBytes == CAN_MAX_DLEN);
  std::uint8_t payload[kMaxPayload];
  return can_split({payload, encode(a, payload)}, kSummaryHeaderBytes, kSummaryPersonBytes, base + kCanSummary,
                   base + kCanSummaryPerson0, out);
}

// What a received frame is to the link.
enum class CanRx : std::uint8_t {
  Request,     // a well-formed controller request, in `q`
  Foreign,     // not ours: extended or remote frame, or an id outside the range
  Unknown,     // in the controller's range, an id this version does not take
  BadLength,   // a request id with a DLC its message cannot have
  BadVersion,  // a request of another protocol version
  BadValue,    // the right length, a field out of its range (a MOTION's moving not 0 or 1)
};

// A data frame (not an error frame) as the robot receives it.
inline CanRx can_classify(const can_frame& f, std::uint32_t base, Request& q) noexcept {
  if (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) return CanRx::Foreign;
  const std::uint32_t id = f.can_id & CAN_SFF_MASK;
  if (id < base + kCanFromController || id >= base + kCanIdSpan) return CanRx::Foreign;
  Command c{};
  switch (id - base) {
    case kCanPing: c = Command::Ping; break;
    case kCanActivityStart: c = Command::ActivityStart; break;
    case kCanActivityStop: c = Command::ActivityStop; break;
    case kCanMotion: c = Command::Motion; break;
    default: return CanRx::Unknown;
  }
  const std::size_t dlc = f.can_dlc < CAN_MAX_DLEN ? f.can_dlc : CAN_MAX_DLEN;
  if (dlc >= 1 && f.data[0] != kVersion) return CanRx::BadVersion;
  if (decode(c, {f.data, dlc}, q)) return CanRx::Request;
  // decode() refuses a MOTION of the right length only for its value.
  return c == Command::Motion && dlc == kMotionBytes ? CanRx::BadValue : CanRx::BadLength;
}

// Bits on the wire of one classic frame with an 11-bit id and `bytes` of
// data, worst-case bit stuffing and the 3-bit interframe space included.
constexpr int can_frame_bits(int bytes) noexcept { return 8 * bytes + 47 + (34 + 8 * bytes - 1) / 4; }

}  // namespace rapport::drivers::link
