// The link to the robot controller (PeopleBot serial, SocketCAN).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>

#include "rapport/hal/counter.hpp"
#include "rapport/hal/person.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::hal {

// What the controller receives once per processed frame.
struct LinkFrame {
  std::uint64_t sequence = 0;
  std::int64_t capture_wall_ns = 0;
  People people;
};

// A controller's request that the daemon acts on, not the driver: starting
// or stopping an activity (the status socket's ?ACTIVITY does the same), or
// telling it that the robot moves or stopped (as ?MOTION does). The driver
// answers everything else (a ping) itself.
inline constexpr std::size_t kMaxRequestName = 16;
inline constexpr std::uint16_t kActivityByName = 0xFFFF;
struct ActivityRequest {
  enum class Kind : std::uint8_t { Start, Stop, Motion };
  Kind kind = Kind::Start;
  std::uint8_t tag = 0;  // the controller's, echoed in the answer
  // Start only: the activity's number, or kActivityByName; the name may be
  // empty when a number is given.
  std::uint16_t number = kActivityByName;
  std::uint8_t name_len = 0;
  char name[kMaxRequestName] = {};
  bool moving = false;  // Motion only: the robot moves (true) or stopped
};
enum class RequestResult : std::uint8_t {
  Done,     // started, stopped (its summary follows), or the motion taken
  Refused,  // understood, not possible now: already running, none running, a bad name
  Busy,     // not taken: the daemon's request queue was full; ask again
};

// An activity's summary when it stops (thesis Eq. 5.8-5.9), for the
// controller: the people with the most frames first.
inline constexpr int kMaxSummaryPeople = 8;
struct ActivityPersonSummary {
  std::int32_t id = 0;
  std::int64_t frames = 0;
  double ghr = 0, mean = 0, sd = 0, max = 0, min = 0;
};
struct ActivitySummary {
  std::uint16_t number = kActivityByName;  // as started; kActivityByName if by name
  double duration_s = 0;
  int people_total = 0;  // people in the activity; the first `count` are listed
  int count = 0;
  ActivityPersonSummary person[kMaxSummaryPeople]{};
};

// The last acknowledgement the link sent the controller, for STATUS.
struct LinkAck {
  enum class Request : std::uint8_t { Ping, ActivityStart, ActivityStop, Motion };
  Request request = Request::Ping;
  std::uint8_t tag = 0;
  RequestResult result = RequestResult::Done;
  std::int64_t sent_mono_ns = 0;  // CLOCK_MONOTONIC
};

// The protocol's names: "ok", "refused", "busy"; "ping", "activity_start",
// "activity_stop", "motion".
const char* to_string(RequestResult r) noexcept;
const char* to_string(LinkAck::Request r) noexcept;

// A link driver's own counters (frames sent, errors by kind) in STATUS.
using LinkCounter = Counter;
inline constexpr std::size_t kMaxLinkCounters = 24;

// Life cycle: open() -> publish()* -> close(), all on the daemon's link
// thread, never the pipeline's: a slow or blocked link costs frames of the
// link, not of perception. open() may allocate and do I/O; publish() must
// not allocate. Errors are values, never exceptions.
class RobotLink {
 public:
  virtual ~RobotLink() = default;
  virtual std::string_view kind() const noexcept = 0;
  virtual Status open() = 0;
  virtual Status publish(const LinkFrame& frame) noexcept = 0;
  virtual void close() noexcept = 0;

  // A link with work of its own between frames (a heartbeat, answering the
  // controller) asks to be serviced at least this often, also while the
  // pipeline sends nothing; zero: publish() is enough. service() is bound
  // by the same rules as publish(); a failure closes and reopens the link.
  virtual std::chrono::milliseconds service_period() const noexcept { return std::chrono::milliseconds(0); }
  virtual Status service() noexcept { return Status::ok(); }

  // The controller's activity requests, which the driver collects while it
  // reads the line (publish(), service()) and the link thread takes after
  // each call, to hand to the daemon. A driver keeps a few; one that has no
  // room answers Busy itself. Link thread only, no allocation.
  virtual bool next_request(ActivityRequest& out) noexcept {
    (void)out;
    return false;
  }
  // The daemon's answer to a request next_request() gave, and a stopped
  // activity's summary: the driver sends them to the controller. Same rules
  // as publish().
  virtual Status answer(const ActivityRequest& request, RequestResult result) noexcept {
    (void)request, (void)result;
    return Status::ok();
  }
  virtual Status send_summary(const ActivitySummary& summary) noexcept {
    (void)summary;
    return Status::ok();
  }

  // The SCORES whose last byte the driver has handed to the device since the
  // last call, one per call: its frame's capture time and when it was
  // written (both CLOCK_REALTIME ns), for the link's latency in STATUS. A
  // frame may be written in a later publish() or service() than its own.
  // Link thread only.
  virtual bool next_written(std::int64_t& capture_wall_ns, std::int64_t& written_wall_ns) noexcept {
    (void)capture_wall_ns, (void)written_wall_ns;
    return false;
  }

  // Any thread, any time: the last ACK sent, false before the first. From
  // one atomic, as the counters are.
  virtual bool last_ack(LinkAck& out) const noexcept {
    (void)out;
    return false;
  }

  // Any thread, any time (STATUS asks from the pipeline thread): the
  // driver's own counters into `out`, returning how many it wrote. Must not
  // allocate or lock: drivers keep them in relaxed atomics.
  virtual std::size_t report_counters(std::span<LinkCounter> out) const noexcept {
    (void)out;
    return 0;
  }
};

}  // namespace rapport::hal
