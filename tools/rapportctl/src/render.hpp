// Human-readable views of the protocol's objects. Missing or mistyped fields
// show as 0 / "?" rather than failing: an older or newer daemon still renders.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace rapportctl {

std::string render_status(const nlohmann::ordered_json& status);
// A table of a "people" array (from PEOPLE or FRAME); "no people" when empty.
std::string render_people(const nlohmann::ordered_json& people);
// A DETECTIONS object: timings and one row per face with its FST1/FST2 values.
std::string render_detections(const nlohmann::ordered_json& detections);
// EXPLAIN: each fuzzy system's inputs, fired rules and outputs for a person.
std::string render_explain(const nlohmann::ordered_json& explain);
// ACTIVITY: the running or last activity and each person's GHR.
std::string render_activity(const nlohmann::ordered_json& activity);
std::string render_motion(const nlohmann::ordered_json& motion);
// One line per object, for `watch` when stdout is not a terminal.
std::string frame_line(const nlohmann::ordered_json& frame);
std::string status_line(const nlohmann::ordered_json& status);
// The whole `watch` screen (without the ANSI clear); either argument may be null.
std::string render_watch(const std::string& socket_path, const nlohmann::ordered_json& status,
                         const nlohmann::ordered_json& frame, unsigned long long frames_seen);

}  // namespace rapportctl
