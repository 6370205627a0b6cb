// ?ACTIVITY on the status socket (daemon/PROTOCOL.md): show the running or
// last activity, start one by name, stop it. The status thread keeps the
// Activity and adds every frame report it drains to it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "rapport/hal/robot_link.hpp"
#include "rapport/perception/scores/activity.hpp"

namespace rapport::daemon {

// `args` is the request's JSON ("" to show); `sequence` and `wall_ns` are
// the last frame's. Returns the ACTIVITY reply or an ERROR; a start and a
// stop's summary also go to `log`, one line per call, when it is set.
nlohmann::ordered_json serve_activity(perception::scores::Activity& a, std::string_view args, std::uint64_t sequence,
                                      std::int64_t wall_ns, const std::function<void(const std::string&)>& log);

// The robot controller's ACTIVITY_START / ACTIVITY_STOP (drivers/link/PROTOCOL.md)
// on the same activity, logged as ?ACTIVITY's are. A start by number only is
// named "activity-N"; `number` keeps the number it was started with
// (hal::kActivityByName for a start by name, here or on the socket).
hal::RequestResult serve_link_activity(perception::scores::Activity& a, std::uint16_t& number,
                                       const hal::ActivityRequest& r, std::uint64_t sequence, std::int64_t wall_ns,
                                       const std::function<void(const std::string&)>& log);

// A stopped activity's summary for the controller: the people with the most
// frames first, as many as it carries.
hal::ActivitySummary summarise(const perception::scores::Activity& a, std::uint16_t number) noexcept;

}  // namespace rapport::daemon
