#include "rapport/hal/robot_link.hpp"

namespace rapport::hal {

const char* to_string(RequestResult r) noexcept {
  switch (r) {
    case RequestResult::Done: return "ok";
    case RequestResult::Refused: return "refused";
    case RequestResult::Busy: return "busy";
  }
  return "?";
}

const char* to_string(LinkAck::Request r) noexcept {
  switch (r) {
    case LinkAck::Request::Ping: return "ping";
    case LinkAck::Request::ActivityStart: return "activity_start";
    case LinkAck::Request::ActivityStop: return "activity_stop";
    case LinkAck::Request::Motion: return "motion";
  }
  return "?";
}

}  // namespace rapport::hal
