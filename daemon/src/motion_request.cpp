#include "motion_request.hpp"

#include <string>

#include "rapport/daemon/status_json.hpp"

namespace rapport::daemon {

namespace {

// Both ways in: a change is logged once, with where it came from (`by`), so
// the log tells an operator's ?MOTION from the controller's.
void set_motion(const StatusServerOptions& opts, bool moving, const char* by) {
  if (moving != opts.moving() && opts.log_notice)
    opts.log_notice(moving ? std::string("motion: the robot moves (") + by + "): detection on the near field"
                           : std::string("motion: the robot stopped (") + by + "): relearning the background");
  opts.set_moving(moving);
}

bool can_tell(const StatusServerOptions& opts) { return opts.set_moving && opts.moving; }

}  // namespace

nlohmann::ordered_json serve_motion(const StatusServerOptions& opts, std::string_view args,
                                    perception::ForegroundKind last_frame) {
  if (!can_tell(opts)) return error_json("?MOTION: no pipeline to tell");
  if (!args.empty()) {
    const auto j = nlohmann::json::parse(args, nullptr, false);
    if (!j.is_object() || j.size() != 1 || !j.contains("moving") || !j["moving"].is_boolean())
      return error_json(R"(?MOTION expects {"moving":true} or {"moving":false})");
    set_motion(opts, j["moving"].get<bool>(), "status socket");
  }
  return motion_json(opts.moving(), last_frame);
}

hal::RequestResult serve_link_motion(const StatusServerOptions& opts, const hal::ActivityRequest& r) {
  if (!can_tell(opts)) {
    if (opts.log_notice) opts.log_notice("robot controller's MOTION refused: no pipeline to tell");
    return hal::RequestResult::Refused;
  }
  set_motion(opts, r.moving, "robot link");
  return hal::RequestResult::Done;
}

}  // namespace rapport::daemon
