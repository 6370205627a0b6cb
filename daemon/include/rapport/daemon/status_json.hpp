// The JSON shapes of the status protocol (daemon/PROTOCOL.md), as pure
// functions of the data the pipeline publishes. Shared by the status server,
// rapportctl's tests and log lines. Objects are ordered_json so "class" comes
// first and stages keep realtime::kStageNames order on the wire.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "rapport/daemon/protocol.hpp"
#include "rapport/daemon/snapshot.hpp"
#include "rapport/perception/scores/activity.hpp"

namespace rapport::daemon {

// Counters only the status server knows; they go into STATUS.clients.
struct ClientCounters {
  int connected = 0;
  int max = 0;  // max_clients as in force (0: not known)
  std::uint64_t dropped_updates = 0;
  std::uint64_t refused = 0;        // told every slot is busy
  std::uint64_t evicted = 0;        // silent clients replaced by a newcomer
  std::uint64_t idle_closed = 0;    // silent clients closed after idle_timeout_s
  std::uint64_t no_descriptor = 0;  // refused for want of a file descriptor
};

// "2026-12-12T20:24:29.123Z" (millisecond precision, like gpsd's "time").
std::string iso8601_utc(std::int64_t wall_ns);

nlohmann::ordered_json person_json(const hal::Person& p);
// people.view() as a JSON array.
nlohmann::ordered_json people_array_json(const hal::People& people);

nlohmann::ordered_json version_json(std::string_view release);
// uptime_s is measured from s.start_mono_ns to now_mono_ns (0 before the
// pipeline published its first snapshot, i.e. while start_mono_ns == 0).
nlohmann::ordered_json status_json(const StatusSnapshot& s, std::int64_t now_mono_ns, const ClientCounters& clients);
nlohmann::ordered_json people_json(const StatusSnapshot& s);
nlohmann::ordered_json detections_json(const StatusSnapshot& s);
// The detection summary of STATUS ("detection").
nlohmann::ordered_json detection_summary_json(const StatusSnapshot& s);
// One line for the debug log: "frame N: 3 faces, 1 accepted; [x,y,w,h] 2.10 m fst1 (0.41) ..."
std::string detection_log_line(std::uint64_t sequence, const DetectionReport& d);
nlohmann::ordered_json frame_json(const FrameReport& r);
nlohmann::ordered_json watch_json(bool enable, double max_hz);
// The running or last activity and every person's GHR (Eq. 5.8-5.9).
nlohmann::ordered_json activity_json(const perception::scores::Activity& a);
// MOTION: what the detector is told of the robot's motion, and the
// foreground the last frame used.
nlohmann::ordered_json motion_json(bool moving, perception::ForegroundKind last_frame);
nlohmann::ordered_json error_json(std::string_view message);

// One wire line: compact JSON + "\r\n". Invalid UTF-8 (e.g. a driver's
// error text) is replaced, never thrown on.
std::string to_line(const nlohmann::ordered_json& j);
void append_line(std::string& out, const nlohmann::ordered_json& j);

}  // namespace rapport::daemon
