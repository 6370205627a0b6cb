// The robot's motion, as whoever commands it tells the daemon: ?MOTION on
// the status socket (daemon/PROTOCOL.md) or the controller's MOTION on the
// robot link (drivers/link/PROTOCOL.md). Both set the pipeline's flag
// (StatusServerOptions::set_moving: detection on the near field while the
// robot moves, the background relearnt after) and log a change alike,
// naming where it came from. Status thread only.
#pragma once

#include <string_view>

#include <nlohmann/json.hpp>

#include "rapport/daemon/status_server.hpp"
#include "rapport/hal/robot_link.hpp"
#include "rapport/perception/detection/detection_frame.hpp"

namespace rapport::daemon {

// `args` is the request's JSON ("" to show); `last_frame` the last processed
// frame's foreground, for the reply. Returns the MOTION reply or an ERROR
// (no pipeline to tell, a malformed request: nothing changes).
nlohmann::ordered_json serve_motion(const StatusServerOptions& opts, std::string_view args,
                                    perception::ForegroundKind last_frame);

// The controller's MOTION (a request of kind Motion): Done once the
// pipeline is told, Refused when there is none to tell.
hal::RequestResult serve_link_motion(const StatusServerOptions& opts, const hal::ActivityRequest& r);

}  // namespace rapport::daemon
