// rapport-robot's output: one line per message from the robot, as text for
// a person or as a JSON object (gpsd-style, with a "class") for a program.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "controller.hpp"

namespace rapport::robot {

// The JSON classes: SCORES, HEARTBEAT, ACTIVITY_SUMMARY, ACK. Unit values
// scaled back to [0, 1] (null when unknown), distances in m, angles in deg;
// a summary's GHR is mean x samples (PROTOCOL.md).
nlohmann::ordered_json to_json(const Message& m);
std::string to_text(const Message& m);

const char* request_name(link::Command c) noexcept;  // "PING", "ACTIVITY_START", ...

}  // namespace rapport::robot
