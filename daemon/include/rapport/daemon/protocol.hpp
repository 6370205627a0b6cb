// The status protocol's vocabulary, in one header shared by rapportd and
// rapportctl (as chrony's candm.h is): its version and history, the request
// names, the object classes and the keys both sides rely on.
// daemon/PROTOCOL.md is the specification of every object and field.
// Header-only and dependency-free: clients include it without the daemon.
#pragma once

#include <string>
#include <string_view>

namespace rapport::protocol {

// A client refuses another major version; minor versions only add.
//   1.0  VERSION, STATUS, PEOPLE, WATCH and FRAME, ERROR
//   1.1  ?DETECTIONS; and STATUS.detection
//   1.2  tracked people in PEOPLE and FRAME, STATUS.tracking
//   1.3  STATUS.cues
//   1.4  the face cues in PEOPLE and FRAME (head_pose, yaw_deg, smile, ...)
//   1.5  the scores in PEOPLE and FRAME (attention, interest and
//        human_response filled in; arms_information, amount_non_occluded);
//        STATUS.link
//   1.6  the gestures in PEOPLE and FRAME (arms, attention_demand,
//        head_motion, gestures_gated), engagement; ?ACTIVITY and GHR;
//        ?EXPLAIN
//   1.7  STATUS.link.activity (the robot controller's activity requests),
//        STATUS.link.latency_ms and STATUS.link.last_ack
//   1.8  STATUS.fps over a wall-clock window, STATUS.last_frame_age_s,
//        source.state "stalled", source.last_capture_age_s and
//        source.counters (the driver's own); the slot
//        counters in STATUS.clients (max, refused, evicted, idle_closed,
//        no_descriptor)
//   1.9  DETECTIONS: timings_ms.background_faces, background_faces and
//        unlearnt (people the background had learnt), totals.unlearnt
//   1.10 ?MOTION (the robot turns or drives); DETECTIONS and
//        STATUS.detection: foreground and moving
inline constexpr int kProtoMajor = 1;
inline constexpr int kProtoMinor = 10;

// The "class" of every object the daemon sends. A request "?NAME;" (or
// "?NAME=JSON;") is answered by the object of class NAME; FRAME and ERROR
// are never asked for.
namespace cls {
inline constexpr std::string_view kVersion = "VERSION";
inline constexpr std::string_view kStatus = "STATUS";
inline constexpr std::string_view kPeople = "PEOPLE";
inline constexpr std::string_view kDetections = "DETECTIONS";
inline constexpr std::string_view kActivity = "ACTIVITY";
inline constexpr std::string_view kExplain = "EXPLAIN";
inline constexpr std::string_view kMotion = "MOTION";
inline constexpr std::string_view kWatch = "WATCH";
inline constexpr std::string_view kFrame = "FRAME";
inline constexpr std::string_view kError = "ERROR";
}  // namespace cls

namespace key {
inline constexpr const char* kClass = "class";
inline constexpr const char* kRelease = "release";            // VERSION
inline constexpr const char* kProtoMajorKey = "proto_major";  // VERSION
inline constexpr const char* kProtoMinorKey = "proto_minor";  // VERSION
inline constexpr const char* kMessage = "message";            // ERROR
inline constexpr const char* kEnable = "enable";              // ?WATCH and WATCH
inline constexpr const char* kMaxHz = "max_hz";               // ?WATCH and WATCH
inline constexpr const char* kSequence = "sequence";          // STATUS, PEOPLE, DETECTIONS, FRAME
inline constexpr const char* kPeople = "people";              // PEOPLE and FRAME: the array; STATUS: the count
}  // namespace key

// The frame of a request on the wire.
inline constexpr char kRequestStart = '?';
inline constexpr char kRequestEnd = ';';
inline constexpr char kRequestArgs = '=';
// "?NAME;", or "?NAME=ARGS;" with ARGS a JSON object.
inline std::string make_request(std::string_view name, std::string_view args = {}) {
  std::string r(1, kRequestStart);
  r += name;
  if (!args.empty()) (r += kRequestArgs) += args;
  return r += kRequestEnd;
}

// The status socket's default path; under systemd $RUNTIME_DIRECTORY/status.sock.
inline constexpr std::string_view kDefaultSocket = "/run/rapportd/status.sock";

}  // namespace rapport::protocol
