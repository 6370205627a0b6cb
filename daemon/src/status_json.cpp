#include "rapport/daemon/status_json.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "rapport/hal/frame_source.hpp"

namespace rapport::daemon {
namespace {

using ojson = nlohmann::ordered_json;

// Floats go out rounded to a sensible resolution: a float widened to double
// would print as 12.300000190734863. Non-finite values stay as they are and
// nlohmann writes them as null.
double rounded(float v, double scale) {
  const double d = static_cast<double>(v);
  if (!std::isfinite(d)) return d;
  return std::round(d * scale) / scale;
}
double ms(float v) { return rounded(v, 1000.0); }

// Fixed-size C strings from the snapshot may lack a terminator.
template <std::size_t N>
std::string_view bounded(const char (&s)[N]) {
  return {s, strnlen(s, N)};
}

ojson stage_json(const StageStats& st, bool with_overruns) {
  ojson j = ojson::object();
  j["p50"] = ms(st.p50_ms);
  j["p99"] = ms(st.p99_ms);
  j["max"] = ms(st.max_ms);
  if (with_overruns) j["overruns"] = st.overruns;
  return j;
}

}  // namespace

std::string iso8601_utc(std::int64_t wall_ns) {
  // Floor division so times before 1970 still format sanely.
  std::int64_t secs = wall_ns / 1'000'000'000;
  std::int64_t rem = wall_ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    --secs;
  }
  const std::time_t t = static_cast<std::time_t>(secs);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];  // room for any int fields, so the compiler can prove no truncation
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(rem / 1'000'000));
  return buf;
}

ojson person_json(const PersonReport& p) {
  ojson j = ojson::object();
  j["id"] = p.id;
  j["head_px"] = {rounded(p.head_px[0], 10.0), rounded(p.head_px[1], 10.0)};
  j["face_rect"] = {p.face_rect[0], p.face_rect[1], p.face_rect[2], p.face_rect[3]};
  j["position_m"] = {rounded(p.position_m[0], 1000.0), rounded(p.position_m[1], 1000.0),
                     rounded(p.position_m[2], 1000.0)};
  j["distance_m"] = rounded(p.distance_m, 1000.0);
  j["angle_deg"] = rounded(p.angle_deg, 10.0);
  j["confidence"] = rounded(p.confidence, 1000.0);
  j["occluded_fraction"] = rounded(p.occluded_fraction, 1000.0);
  j["age_frames"] = p.age_frames;
  j["interest"] = rounded(p.interest, 1000.0);
  j["human_response"] = rounded(p.human_response, 1000.0);
  return j;
}

ojson people_array_json(const std::array<PersonReport, kMaxPeople>& people, std::int32_t count) {
  ojson arr = ojson::array();
  const int n = count < 0 ? 0 : (count > kMaxPeople ? kMaxPeople : count);
  for (int i = 0; i < n; ++i) arr.push_back(person_json(people[static_cast<std::size_t>(i)]));
  return arr;
}

ojson version_json(std::string_view release) {
  ojson j = ojson::object();
  j["class"] = "VERSION";
  j["release"] = release;
  j["proto_major"] = kProtoMajor;
  j["proto_minor"] = kProtoMinor;
  return j;
}

ojson status_json(const StatusSnapshot& s, std::int64_t now_mono_ns, const ClientCounters& clients) {
  ojson j = ojson::object();
  j["class"] = "STATUS";
  const double uptime = (s.start_mono_ns > 0 && now_mono_ns > s.start_mono_ns)
                            ? static_cast<double>(now_mono_ns - s.start_mono_ns) / 1e9
                            : 0.0;
  j["uptime_s"] = std::round(uptime * 1000.0) / 1000.0;
  j["sequence"] = s.sequence;

  ojson src = ojson::object();
  src["kind"] = bounded(s.source_kind);
  src["state"] = hal::to_string(s.source_state);
  if (const auto err = bounded(s.source_error); !err.empty()) src["error"] = err;
  j["source"] = std::move(src);

  j["frames"] = {{"captured", s.captured},
                 {"processed", s.processed},
                 {"dropped", s.dropped},
                 {"skipped", s.skipped}};
  j["fps"] = rounded(s.fps, 100.0);
  j["budget_ms"] = ms(s.budget_ms);
  j["frame_ms"] = stage_json(s.frame, false);
  j["deadline_misses"] = s.deadline_misses;

  ojson stages = ojson::object();
  for (std::size_t i = 0; i < kStageNames.size(); ++i)
    stages[kStageNames[i]] = stage_json(s.stages[i], true);
  j["stages"] = std::move(stages);

  const auto per_frame = [](double v) { return std::isfinite(v) ? std::round(v * 1000.0) / 1000.0 : v; };
  j["allocations_per_frame"] = per_frame(s.allocations_per_frame);
  j["camera_allocations_per_frame"] = per_frame(s.camera_allocations_per_frame);
  j["tracker_budget_cuts"] = s.tracker_budget_cuts;
  const int n = s.people_count < 0 ? 0 : (s.people_count > kMaxPeople ? kMaxPeople : s.people_count);
  j["people"] = n;
  j["clients"] = {{"connected", clients.connected},
                  {"dropped_updates", clients.dropped_updates},
                  {"reports_dropped", s.reports_dropped}};
  j["record"] = {{"dropped", s.record_dropped}, {"errors", s.record_errors}};
  return j;
}

ojson people_json(const StatusSnapshot& s) {
  ojson j = ojson::object();
  j["class"] = "PEOPLE";
  j["sequence"] = s.sequence;
  j["people"] = people_array_json(s.people, s.people_count);
  return j;
}

ojson frame_json(const FrameReport& r) {
  ojson j = ojson::object();
  j["class"] = "FRAME";
  j["sequence"] = r.sequence;
  j["time"] = iso8601_utc(r.capture_wall_ns);
  j["frame_ms"] = ms(r.frame_ms);
  j["latency_ms"] = ms(r.latency_ms);
  j["people"] = people_array_json(r.people, r.people_count);
  return j;
}

ojson watch_json(bool enable, double max_hz) {
  ojson j = ojson::object();
  j["class"] = "WATCH";
  j["enable"] = enable;
  j["max_hz"] = max_hz;
  return j;
}

ojson error_json(std::string_view message) {
  ojson j = ojson::object();
  j["class"] = "ERROR";
  j["message"] = message;
  return j;
}

void append_line(std::string& out, const ojson& j) {
  out += j.dump(-1, ' ', false, ojson::error_handler_t::replace);
  out += "\r\n";
}

std::string to_line(const ojson& j) {
  std::string s;
  append_line(s, j);
  return s;
}

}  // namespace rapport::daemon
