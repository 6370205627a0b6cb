// The controller's end of the robot link (drivers/link/PROTOCOL.md): what
// the robot sends, decoded from the serial line's bytes or from CAN frames,
// and the requests the controller sends, encoded for either. rapport-robot's
// logic, kept apart from its I/O so tests drive it with bytes and frames.
#pragma once

#include <linux/can.h>

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "rapport/drivers/link/arcos.hpp"
#include "rapport/drivers/link/protocol.hpp"

namespace rapport::robot {

namespace link = rapport::drivers::link;

// One message from the robot.
struct Message {
  link::Command command = link::Command::Heartbeat;  // Scores, Heartbeat, ActivitySummary or Ack
  link::Scores scores{};
  link::Heartbeat heartbeat{};
  link::ActivitySummary summary{};
  link::Ack ack{};
  // CAN only: a SCORES or ACTIVITY_SUMMARY whose person frames did not all
  // arrive before the next header; the people received are kept.
  bool incomplete = false;
};
using MessageSink = std::function<void(const Message&)>;

struct ReceiveCounters {
  std::uint64_t messages = 0;
  std::uint64_t incomplete = 0;  // CAN: person frames missing
  std::uint64_t unknown = 0;     // a well-framed message of an id this version does not know
  std::uint64_t malformed = 0;   // CAN: a frame of a known id with a wrong length or version
};

// The serial line: ARCOS frames in any split, resynchronising after garbage.
class SerialReceiver {
 public:
  void feed(std::span<const std::uint8_t> bytes, const MessageSink& sink);
  const link::ArcosCounters& framing() const noexcept { return decoder_.counters(); }
  const ReceiveCounters& counters() const noexcept { return counters_; }

 private:
  link::ArcosDecoder decoder_;
  ReceiveCounters counters_;
};

// CAN: a SCORES is a FRAME_START and its PERSON_i frames, an ACTIVITY_SUMMARY
// a SUMMARY and its SUMMARY_PERSON_i frames; each is given to the sink once
// its last person frame arrives, or as incomplete when the next header comes
// first (call flush() at the end for one still open).
class CanReceiver {
 public:
  explicit CanReceiver(std::uint32_t base_id);
  void feed(const can_frame& f, const MessageSink& sink);
  void flush(const MessageSink& sink);
  const ReceiveCounters& counters() const noexcept { return counters_; }

 private:
  // A header and its records as they come in, rebuilt into the message's
  // payload, which the protocol's decoder then reads as a whole.
  struct Assembly {
    link::Command command;
    std::uint32_t header_offset, first_record_offset;  // from base_id
    std::size_t header_bytes, record_bytes, count_at;  // count_at: the header's count byte
    int max_records;
    std::uint8_t payload[link::kMaxPayload] = {};
    std::size_t len = 0;
    int expected = 0, got = 0;
    bool open = false;
  };
  // True when the frame was this assembly's (header or record).
  bool assemble(Assembly& a, std::uint32_t offset, std::span<const std::uint8_t> data, const MessageSink& sink);
  void finish(Assembly& a, const MessageSink& sink);
  std::uint32_t base_;
  Assembly scores_, summary_;
  ReceiveCounters counters_;
};

// A request parsed from the command line or a typed line:
//   "ping", "activity start NAME", "activity start NUMBER", "activity stop",
//   "motion start" (the robot moves), "motion stop" (it stopped).
// A start by number sends no name. Errors name what is wrong.
Result<link::Request> parse_request(const std::vector<std::string>& words, std::uint8_t tag);

// The request, framed for the serial line, or as one CAN frame (a name
// longer than the CAN frame holds is an error).
std::vector<std::uint8_t> serial_frame(const link::Request& r);
Result<can_frame> can_request_frame(const link::Request& r, std::uint32_t base_id);

}  // namespace rapport::robot
